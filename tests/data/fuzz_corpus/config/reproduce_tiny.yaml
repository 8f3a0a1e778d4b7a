# A small reproduce plan for tests/pipeline/reproduce_test.cpp: learn on the tiny preset, rebuild
# it with its own alphabet, and one real-data entry that is skipped when the folder is absent.
real_data: does_not_exist
quick:
  set: ["learning.max_candidates=20"]
experiments:
  - name: tiny
    section: "test: learn"
    input: preset:tiny
    set: ["learning.max_candidates=40"]
    paper: single_scene
  - name: tiny_rebuild
    section: "test: rebuild"
    input: preset:tiny
    alphabet_from: tiny
    paper: rebuild
  - name: absent
    section: "test: skipped"
    input: real:nowhere/scan.pcd
