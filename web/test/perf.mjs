// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Load time and frame rate of a `recur3d view` page with a large cloud, in headless chromium
// (WebGL on SwiftShader, i.e. on the CPU: a machine with a GPU draws far faster). Not in ctest.
//
//   node web/test/perf.mjs --recur3d build/recur3d --work DIR [--points 2000000] [--seconds 4]
//
// Makes a synthetic scan of --points points (synthetic_scan.py), compresses it, writes the page
// of the compact file with the scan as its original (two layers of about --points points each),
// opens it and prints one JSON object: page size, load times, and frames per second while the
// camera turns, for the decoded points alone, with the original too, and decimated.
import { execFileSync } from 'node:child_process';
import { mkdirSync, statSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

import { launch, loadDependencies, openPage, settle } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const arg = (name, fallback) => {
    const i = process.argv.indexOf(name);
    return i >= 0 && process.argv[i + 1] ? process.argv[i + 1] : fallback;
};
const recur3d = resolve(arg('--recur3d', 'build/recur3d'));
const work = resolve(arg('--work', '/tmp/recur3d_view_perf'));
const points = Number(arg('--points', '2000000'));
const seconds = Number(arg('--seconds', '4'));

const { chromium } = await loadDependencies();
mkdirSync(work, { recursive: true });
const ply = join(work, 'scan.ply'), r3d = join(work, 'scan.r3d'), html = join(work, 'scan_view.html');
const timed = (f) => { const t = Date.now(); f(); return (Date.now() - t) / 1000; };
let alpha;
const genS = timed(() => {
    alpha = execFileSync('/usr/bin/python3', [join(here, 'synthetic_scan.py'), '--points', String(points), '--out', ply])
        .toString().trim().split(/\s+/);
});
const sets = ['--set', 'input.alpha_h_deg=' + alpha[0], '--set', 'input.alpha_v_deg=' + alpha[1]];
const compressS = timed(() => execFileSync(recur3d, ['--quiet', 'compress', '--input', ply, '--out', r3d, ...sets]));
const viewS = timed(() => execFileSync(recur3d, ['--quiet', 'view', '--model', r3d, '--input', ply, '--out', html, ...sets]));

const browser = await launch(chromium);
const result = { points, page_mb: statSync(html).size / 1e6, synthetic_s: genS, compress_s: compressS, view_s: viewS };
try {
    const { page, errors, requests, wallMs } = await openPage(browser, html, { timeoutMs: 300000 });
    const state = await page.evaluate(() => ({ ...window.recur3dViewer }));
    if (state.error || errors.length || requests.length)
        throw new Error('page failed: ' + JSON.stringify({ error: state.error, errors, requests }));
    result.load_wall_ms = wallMs;        // navigation start to the first frame drawn
    result.load_script_ms = state.loadMs;  // the page's script: decode, upload, first frame
    result.layers = await page.evaluate(() => [...document.querySelectorAll('#layers label')].map((l) => l.textContent));
    const fps = async (label, asMoving = false) => {
        await settle(page);
        const r = await page.evaluate(([ms, m]) => window.recur3dViewer.measureFps(ms, m), [seconds * 1000, asMoving]);
        const v = await page.evaluate(() => ({ budget: window.recur3dViewer.movingBudget,
                                               full_frame_ms: window.recur3dViewer.lastFullFrameMs }));
        result['fps_' + label] = { fps: Number(r.fps.toFixed(2)), frames: r.frames, drawn: r.drawn,
                                   moving_budget: v.budget, last_full_frame_ms: Math.round(v.full_frame_ms) };
    };
    await fps('decoded');                   // the layers visible at first
    await page.click('#layer-original');
    await fps('decoded_and_original');
    await page.locator('#decimate').fill('67');  // 10 %
    await fps('decimated_10pct');
    await fps('decimated_10pct_moving', true);  // as while dragging: the moving budget applies
    await page.locator('#decimate').fill('100');
    await fps('all_moving', true);
    // A toggle with everything shown: input to the next frame drawn.
    await page.locator('#decimate').fill('100');
    await settle(page);
    const t0 = Date.now();
    await page.click('#layer-original');
    await settle(page);
    result.toggle_ms = Date.now() - t0;
    await page.screenshot({ path: join(work, 'scan_view.png') });
} finally {
    await browser.close();
}
console.log(JSON.stringify(result, null, 1));
