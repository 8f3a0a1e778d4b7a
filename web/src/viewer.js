// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// The interactive page of `recur3d view`: point layers (original scans, the reconstruction
// coloured as the paper's figures, uncovered data points), orbit/pan/zoom, point size, a
// decimation slider, the word gallery (a click highlights the word's instances), the BIC curve
// and the metrics. Everything comes from the data scripts recur3d wrote into the page (the
// format is in web/README.md); nothing is fetched.
//
// Large data sets: every layer's positions and ids are uploaded to the GPU once, in the random
// order recur3d wrote them in, so the first k points of a layer are a uniform sample of it and
// decimation is only a draw range (no re-upload, no copy). While the camera moves, at most a
// budget of points is drawn, set from the measured cost of the last full frame so that a frame
// takes about MOVING_FRAME_MS (a GPU draws millions of points in that time, a software
// renderer far fewer); the full set is drawn again when it stops.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const MOVING_BUDGET = 400000;   // points drawn while orbiting until a full frame was timed
const MOVING_FRAME_MS = 40;      // the time a frame may take while the camera moves
const MIN_MOVING_BUDGET = 20000; // never fewer points than this while moving
const TIMED_MIN_POINTS = 100000; // full frames of fewer points are not timed (overhead rules)
const GALLERY_LIMIT = 256;     // word tiles shown (most instances first)
const NO_SELECTION = -1;

const api = { ready: false, error: null, frames: 0, drawn: 0, loadMs: 0 };
window.recur3dViewer = api;

function fail(message) {
    api.error = message;
    const box = document.getElementById('message');
    if (box) box.textContent = message;
    console.error('recur3d view: ' + message);
}

// ---------------------------------------------------------------------------------------------
// Data

function decodeBase64(text) {
    if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
    const bin = atob(text);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out;
}

const TYPED = { float32: Float32Array, uint16: Uint16Array, uint8: Uint8Array };

function readBlob(meta, name) {
    if (!name) return null;
    const desc = meta.blobs[name];
    const el = document.getElementById('recur3d-blob-' + name);
    if (!desc || !el) throw new Error('data array "' + name + '" is missing from the page');
    const bytes = decodeBase64(el.textContent.trim());
    const Type = TYPED[desc.type];
    if (!Type) throw new Error('data array "' + name + '" has unknown type ' + desc.type);
    if (bytes.length !== desc.length * Type.BYTES_PER_ELEMENT)
        throw new Error('data array "' + name + '": ' + bytes.length + ' bytes, expected ' +
                        desc.length * Type.BYTES_PER_ELEMENT);
    el.textContent = '';  // the base64 text is no longer needed: let it be collected
    return new Type(bytes.buffer, bytes.byteOffset, desc.length);
}

const css = (c) => 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
const vec3 = (c) => new THREE.Vector3(c[0] / 255, c[1] / 255, c[2] / 255);
const fmtCount = (n) => n.toLocaleString('en-US');

// ---------------------------------------------------------------------------------------------
// Shaders: one for every point layer. Colour modes: 0 constant, 1 by word (most frequent,
// other, no word, selected), 2 by height, 3 by scan.

const VERTEX = `
attribute float id;
uniform float uSize;
uniform float uPixelRatio;
uniform float uClipZ;
uniform int uMode;
uniform float uSelected;
uniform float uMostFrequent;
uniform float uNoWord;
uniform vec3 uColour;
uniform vec3 uMostColour;
uniform vec3 uOtherColour;
uniform vec3 uNoWordColour;
uniform vec3 uHighlight;
uniform vec2 uZRange;
uniform vec3 uPalette[8];
varying vec3 vColour;

vec3 heightColour(float t) {
    // A short blue-green-yellow-brown ramp, light enough for black and blue to stand out.
    vec3 a = vec3(0.27, 0.45, 0.70), b = vec3(0.36, 0.68, 0.55), c = vec3(0.86, 0.80, 0.45),
         d = vec3(0.70, 0.50, 0.38);
    if (t < 0.33) return mix(a, b, t / 0.33);
    if (t < 0.66) return mix(b, c, (t - 0.33) / 0.33);
    return mix(c, d, (t - 0.66) / 0.34);
}

void main() {
    if (position.z > uClipZ) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume
        gl_PointSize = 0.0;
        return;
    }
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
    gl_PointSize = uSize * uPixelRatio;
    if (uMode == 1) {
        if (abs(id - uSelected) < 0.5) vColour = uHighlight;
        else if (abs(id - uMostFrequent) < 0.5) vColour = uMostColour;
        else if (abs(id - uNoWord) < 0.5) vColour = uNoWordColour;
        else vColour = uOtherColour;
    } else if (uMode == 2) {
        vColour = heightColour(clamp((position.z - uZRange.x) / max(uZRange.y - uZRange.x, 1e-6), 0.0, 1.0));
    } else if (uMode == 3) {
        vColour = uPalette[int(mod(id + 0.5, 8.0))];
    } else {
        vColour = uColour;
    }
}`;

const FRAGMENT = `
uniform float uRound;
varying vec3 vColour;
void main() {
    if (uRound > 0.5 && length(gl_PointCoord - vec2(0.5)) > 0.5) discard;
    gl_FragColor = vec4(vColour, 1.0);
}`;

const MODES = { constant: 0, word: 1, height: 2, scan: 3 };
const PALETTE = [[78, 121, 167], [242, 142, 43], [89, 161, 79], [225, 87, 89], [118, 183, 178],
                 [176, 122, 161], [156, 117, 95], [186, 176, 172]];

// ---------------------------------------------------------------------------------------------
// The page

function main() {
    const t0 = performance.now();
    const meta = JSON.parse(document.getElementById('recur3d-meta').textContent);
    if (meta.format !== 'recur3d.view' || meta.version !== 1)
        throw new Error('unsupported page data ' + meta.format + ' ' + meta.version);
    document.getElementById('title').textContent = meta.title;
    document.getElementById('subtitle').textContent = meta.subtitle || '';

    const viewport = document.getElementById('viewport');
    const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setClearColor(new THREE.Color(vec3(meta.background)), 1);
    viewport.prepend(renderer.domElement);
    renderer.domElement.id = 'scene';
    renderer.domElement.tabIndex = 0;

    const scene = new THREE.Scene();
    const box = meta.box;  // relative to meta.centre (positions are stored that way)
    const size = new THREE.Vector3().fromArray(box.hi).sub(new THREE.Vector3().fromArray(box.lo));
    const radius = Math.max(0.5 * size.length(), 1e-3);
    const camera = new THREE.PerspectiveCamera(50, 1, radius / 1000, radius * 100);
    camera.up.set(0, 0, 1);  // the data are z-up
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.screenSpacePanning = true;
    controls.zoomToCursor = true;

    const colours = meta.colours;
    const shared = {
        uSize: { value: 2.0 },
        uPixelRatio: { value: renderer.getPixelRatio() },
        uClipZ: { value: 1e30 },
        uSelected: { value: NO_SELECTION },
        uMostFrequent: { value: meta.mostFrequentWord },
        uNoWord: { value: meta.noWordId },
        uMostColour: { value: vec3(colours.mostFrequent) },
        uOtherColour: { value: vec3(colours.otherWords) },
        uNoWordColour: { value: vec3(colours.direct) },
        uHighlight: { value: vec3(colours.highlight) },
        uZRange: { value: new THREE.Vector2(meta.zRange[0], meta.zRange[1]) },
        uPalette: { value: PALETTE.map(vec3) },
        uRound: { value: 0.0 },
    };
    function material(mode, colour) {
        return new THREE.ShaderMaterial({
            uniforms: { ...shared, uMode: { value: mode }, uColour: { value: vec3(colour) } },
            vertexShader: VERTEX,
            fragmentShader: FRAGMENT,
        });
    }

    // Layers: one THREE.Points each, uploaded once.
    const layers = meta.layers.map((desc) => {
        const positions = readBlob(meta, desc.positions);
        const geometry = new THREE.BufferGeometry();
        geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
        const ids = desc.ids ? readBlob(meta, desc.ids) : new Uint8Array(desc.points);
        geometry.setAttribute('id', new THREE.BufferAttribute(ids, 1));
        geometry.boundingSphere = new THREE.Sphere(new THREE.Vector3(), 1e30);  // never culled
        const points = new THREE.Points(geometry, material(MODES[desc.colouring], desc.colour));
        points.frustumCulled = false;
        points.visible = desc.visible;
        scene.add(points);
        return { desc, points, n: desc.points };
    });

    // Word points and instances, for the gallery and the highlight of a selected word.
    const wordPoints = readBlob(meta, meta.wordPoints) || new Float32Array(0);
    const instanceWords = readBlob(meta, meta.instanceWords) || new Uint16Array(0);
    const instanceT = readBlob(meta, meta.instanceTransforms) || new Float32Array(0);
    const words = new Map(meta.words.map((w) => [w.id, w]));
    const overlayGeometry = new THREE.BufferGeometry();
    overlayGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(0), 3));
    overlayGeometry.setAttribute('id', new THREE.BufferAttribute(new Uint8Array(0), 1));
    const overlayMaterial = material(MODES.constant, colours.highlight);
    overlayMaterial.uniforms.uSize = { value: shared.uSize.value + 1 };
    const overlay = new THREE.Points(overlayGeometry, overlayMaterial);
    overlay.frustumCulled = false;
    scene.add(overlay);

    // --- drawing on demand --------------------------------------------------------------
    let fraction = 1.0, moving = false, lodWhileMoving = true, pending = false;
    let movingBudget = MOVING_BUDGET;
    api.movingBudget = movingBudget;
    function applyDrawRanges() {
        let want = 0;
        for (const l of layers) if (l.points.visible) want += Math.ceil(l.n * fraction);
        const scale = moving && lodWhileMoving && want > movingBudget ? movingBudget / want : 1;
        api.drawn = 0;
        for (const l of layers) {
            const count = Math.min(l.n, Math.ceil(l.n * fraction * scale));
            l.points.geometry.setDrawRange(0, count);
            if (l.points.visible) api.drawn += count;
        }
        status();
    }
    // A frame at rest is timed to its end (a one-pixel read waits for the GPU), and its cost per
    // point sets the budget of the frames drawn while the camera moves.
    const gl = renderer.getContext();
    const onePixel = new Uint8Array(4);
    function render() {
        pending = false;
        const timed = !moving && api.drawn >= TIMED_MIN_POINTS;
        const t = performance.now();
        renderer.render(scene, camera);
        api.frames += 1;
        if (timed) {
            gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, onePixel);
            const ms = performance.now() - t;
            api.lastFullFrameMs = ms;
            movingBudget = Math.max(MIN_MOVING_BUDGET, Math.round(MOVING_FRAME_MS * api.drawn / Math.max(ms, 1e-3)));
            api.movingBudget = movingBudget;
            const label = document.getElementById('lod-moving-label');
            if (label) label.textContent = 'fewer points while moving (' + fmtCount(movingBudget) + ')';
        }
    }
    function requestRender() {
        if (!pending) {
            pending = true;
            requestAnimationFrame(render);
        }
    }
    function resize() {
        const w = Math.max(1, viewport.clientWidth), h = Math.max(1, viewport.clientHeight);
        renderer.setSize(w, h, false);
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
        requestRender();
    }
    const total = layers.reduce((s, l) => s + l.n, 0);
    function status() {
        document.getElementById('status').textContent =
            fmtCount(api.drawn) + ' of ' + fmtCount(total) + ' points drawn' +
            (moving && lodWhileMoving && api.drawn < total ? ' (fewer while moving)' : '');
    }
    controls.addEventListener('change', requestRender);
    controls.addEventListener('start', () => { moving = true; applyDrawRanges(); });
    controls.addEventListener('end', () => { moving = false; applyDrawRanges(); requestRender(); });
    new ResizeObserver(resize).observe(viewport);

    // The initial view: as the PNG pictures' (render/auto_camera): from behind the scene (−y),
    // turned 30° in azimuth, 35° down, at the distance where every corner of the 1–99 % box
    // projects inside the canvas with a 4 % margin (each corner gives a linear lower bound).
    function resetView() {
        const el = 35 * Math.PI / 180, az = 30 * Math.PI / 180;
        const toEye = new THREE.Vector3(-Math.sin(az) * Math.cos(el), -Math.cos(az) * Math.cos(el),
                                        Math.sin(el));
        const lo = new THREE.Vector3().fromArray(box.lo), hi = new THREE.Vector3().fromArray(box.hi);
        const centre = lo.clone().add(hi).multiplyScalar(0.5);
        const half = hi.clone().sub(lo).multiplyScalar(0.5).max(new THREE.Vector3(1e-3, 1e-3, 1e-3));
        const forward = toEye.clone().negate();
        const right = forward.clone().cross(camera.up).normalize();
        const up = right.clone().cross(forward);
        const tanV = Math.tan(0.5 * camera.fov * Math.PI / 180) * 0.96, tanH = tanV * camera.aspect;
        let dist = 0;
        for (let c = 0; c < 8; ++c) {
            const q = new THREE.Vector3(c & 1 ? half.x : -half.x, c & 2 ? half.y : -half.y, c & 4 ? half.z : -half.z);
            const s = q.dot(forward);
            dist = Math.max(dist, Math.abs(q.dot(right)) / tanH - s, Math.abs(q.dot(up)) / tanV - s, 1e-3 - s);
        }
        controls.target.copy(centre);
        camera.position.copy(centre).addScaledVector(toEye, dist);
        controls.update();
        requestRender();
    }

    // --- layers panel -----------------------------------------------------------------------
    const layerBox = document.getElementById('layers');
    for (const l of layers) {
        const row = document.createElement('div');
        row.className = 'row';
        const input = document.createElement('input');
        input.type = 'checkbox';
        input.id = 'layer-' + l.desc.key;
        input.checked = l.points.visible;
        input.addEventListener('change', () => {
            l.points.visible = input.checked;
            applyDrawRanges();
            requestRender();
        });
        const label = document.createElement('label');
        label.htmlFor = input.id;
        const swatch = document.createElement('span');
        swatch.className = 'swatch';
        swatch.style.background = l.desc.colouring === 'height'
            ? 'linear-gradient(90deg, rgb(69,115,179), rgb(219,204,115))'
            : css(l.desc.colouring === 'word' ? colours.mostFrequent : l.desc.colour);
        if (l.desc.colouring === 'word') {
            const s2 = document.createElement('span');
            s2.className = 'swatch';
            s2.style.background = css(colours.otherWords);
            label.append(swatch, s2);
        } else {
            label.append(swatch);
        }
        label.append(l.desc.label + ' ');
        const count = document.createElement('span');
        count.className = 'count';
        count.textContent = fmtCount(l.n);
        label.append(count);
        row.append(input, label);
        layerBox.append(row);
        if (l.desc.note) {
            const note = document.createElement('div');
            note.className = 'count';
            note.style.marginLeft = '22px';
            note.textContent = l.desc.note;
            layerBox.append(note);
        }
    }

    // --- view controls ------------------------------------------------------------------
    const viewBox = document.getElementById('view-controls');
    function slider(id, text, min, max, step, value, show, onInput) {
        const row = document.createElement('div');
        row.className = 'row';
        const label = document.createElement('label');
        label.htmlFor = id;
        label.textContent = text;
        label.style.flex = '0 0 88px';
        const input = document.createElement('input');
        Object.assign(input, { type: 'range', id, min, max, step, value });
        const out = document.createElement('output');
        const update = () => { out.textContent = show(Number(input.value)); };
        input.addEventListener('input', () => { onInput(Number(input.value)); update(); requestRender(); });
        update();
        row.append(label, input, out);
        viewBox.append(row);
        return input;
    }
    slider('point-size', 'point size', 1, 12, 0.5, 2, (v) => v + ' px', (v) => {
        shared.uSize.value = v;
        overlayMaterial.uniforms.uSize.value = v + 1;
        shared.uRound.value = v >= 3 ? 1 : 0;
    });
    // Points shown: 0..100 on the slider is a fraction from 1/1000 to 1, logarithmic.
    const toFraction = (v) => Math.pow(10, 3 * (v / 100 - 1));
    slider('decimate', 'points shown', 0, 100, 1, 100,
           (v) => (100 * toFraction(v)).toPrecision(v >= 67 ? 3 : 2) + ' %', (v) => {
               fraction = toFraction(v);
               applyDrawRanges();
           });
    const zLo = meta.zExtent[0], zHi = meta.zExtent[1];
    const clip = slider('clip-z', 'cut above z', 0, 1000, 1, 1000, (v) =>
        v >= 1000 ? 'off' : (meta.centre[2] + zLo + (zHi - zLo) * v / 1000).toFixed(2) + ' m', (v) => {
            shared.uClipZ.value = v >= 1000 ? 1e30 : zLo + (zHi - zLo) * v / 1000;
        });
    if (meta.clipZ !== null && meta.clipZ !== undefined && zHi > zLo) {
        clip.value = String(Math.round(1000 * Math.min(1, Math.max(0, (meta.clipZ - zLo) / (zHi - zLo)))));
        clip.dispatchEvent(new Event('input'));
    }
    {
        const row = document.createElement('div');
        row.className = 'row';
        const input = document.createElement('input');
        Object.assign(input, { type: 'checkbox', id: 'lod-moving', checked: true });
        input.addEventListener('change', () => { lodWhileMoving = input.checked; });
        const label = document.createElement('label');
        label.htmlFor = input.id;
        label.id = 'lod-moving-label';
        label.textContent = 'fewer points while moving (' + fmtCount(movingBudget) + ')';
        row.append(input, label);
        viewBox.append(row);
    }
    const original = layers.find((l) => l.desc.colouring === 'height');
    if (original && meta.scans.length > 1) {
        const row = document.createElement('div');
        row.className = 'row';
        const label = document.createElement('label');
        label.htmlFor = 'original-colour';
        label.textContent = 'colour the original by';
        const select = document.createElement('select');
        select.id = 'original-colour';
        for (const m of ['height', 'scan']) select.add(new Option(m, m));
        select.addEventListener('change', () => {
            original.points.material.uniforms.uMode.value = MODES[select.value];
            requestRender();
        });
        row.append(label, select);
        viewBox.append(row);
    }
    {
        const row = document.createElement('div');
        row.className = 'row';
        const button = document.createElement('button');
        button.type = 'button';
        button.id = 'reset-view';
        button.textContent = 'reset view';
        button.addEventListener('click', resetView);
        const hint = document.createElement('span');
        hint.className = 'count';
        hint.textContent = 'drag: orbit · right drag / shift: pan · wheel: zoom';
        row.append(button, hint);
        viewBox.append(row);
    }

    // --- metrics and BIC ----------------------------------------------------------------
    const table = document.getElementById('metrics');
    for (const [label, value] of meta.metrics) {
        const tr = table.insertRow();
        tr.insertCell().textContent = label;
        tr.insertCell().textContent = value;
    }
    if (meta.metrics.length === 0) document.getElementById('metrics-section').hidden = true;
    drawBic(document.getElementById('bic'), meta.history);

    // --- word gallery -------------------------------------------------------------------
    let selected = NO_SELECTION;
    const tiles = new Map();
    function select(id) {
        selected = selected === id ? NO_SELECTION : id;
        shared.uSelected.value = selected;
        for (const [wid, tile] of tiles) {
            tile.el.classList.toggle('selected', wid === selected);
            drawWordTile(tile.canvas, tile.word, wid === selected);
        }
        document.getElementById('clear-selection').disabled = selected === NO_SELECTION;
        // The selected word's points placed by each of its instances (T·s, Eq. 2).
        let n = 0;
        const w = words.get(selected);
        const pos = [];
        if (w) {
            for (let j = 0; j < instanceWords.length; ++j) {
                if (instanceWords[j] !== selected) continue;
                const T = instanceT.subarray(12 * j, 12 * j + 12);
                for (let k = 0; k < w.points; ++k) {
                    const o = 3 * (w.offset + k);
                    const x = wordPoints[o], y = wordPoints[o + 1], z = wordPoints[o + 2];
                    pos.push(T[0] * x + T[1] * y + T[2] * z + T[9],
                             T[3] * x + T[4] * y + T[5] * z + T[10],
                             T[6] * x + T[7] * y + T[8] * z + T[11]);
                    ++n;
                }
            }
        }
        overlayGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pos), 3));
        overlayGeometry.setAttribute('id', new THREE.BufferAttribute(new Uint8Array(n), 1));
        api.selectedWord = selected;
        api.overlayPoints = n;
        requestRender();
    }
    function drawWordTile(canvas, w, isSelected) {
        const ctx = canvas.getContext('2d');
        const px = canvas.width;
        ctx.fillStyle = '#ffffff';
        ctx.fillRect(0, 0, px, px);
        // Word frame: z = normal toward the sensor, y = upright; seen 40° off the normal from
        // the upper right, as the PNG gallery (render_word_gallery). Orthographic, radius δ fills
        // the tile.
        const d = new THREE.Vector3(0.45, 0.45, 0.77).normalize();
        const right = new THREE.Vector3(0, 1, 0).cross(d).normalize();
        const up = d.clone().cross(right);
        const r = meta.deltaM > 0 ? meta.deltaM : 1;
        const pts = [];
        for (let k = 0; k < w.points; ++k) {
            const o = 3 * (w.offset + k);
            const p = new THREE.Vector3(wordPoints[o], wordPoints[o + 1], wordPoints[o + 2]);
            pts.push([p.dot(right), p.dot(up), p.dot(d)]);
        }
        pts.sort((a, b) => a[2] - b[2]);
        const c = isSelected ? colours.highlight
                             : (w.id === meta.mostFrequentWord ? colours.mostFrequent : colours.otherWords);
        const dot = Math.max(2, px / 45);
        for (const [x, y, z] of pts) {
            const shade = 0.7 + 0.3 * Math.min(1, Math.max(0, (z / r + 1) / 2));
            ctx.fillStyle = css(c.map((v) => Math.round(v * shade)));
            ctx.fillRect(px / 2 + (x / r) * px * 0.46 - dot / 2, px / 2 - (y / r) * px * 0.46 - dot / 2, dot, dot);
        }
    }
    const gallery = document.getElementById('gallery');
    const byUse = [...meta.words].sort((a, b) => b.instances - a.instances || a.id - b.id);
    for (const w of byUse.slice(0, GALLERY_LIMIT)) {
        const el = document.createElement('div');
        el.className = 'word';
        el.id = 'word-' + w.id;
        el.dataset.word = String(w.id);
        el.title = 'word ' + w.id + ': ' + w.instances + ' instances, ' + w.points + ' points';
        const canvas = document.createElement('canvas');
        canvas.width = canvas.height = 120 * Math.min(2, window.devicePixelRatio || 1);
        el.append(canvas, 'word ' + w.id + ' · ' + fmtCount(w.instances) + '×');
        el.addEventListener('click', () => select(w.id));
        gallery.append(el);
        tiles.set(w.id, { el, canvas, word: w });
        drawWordTile(canvas, w, false);
    }
    document.getElementById('gallery-note').textContent = meta.words.length === 0
        ? 'this file has no words'
        : fmtCount(meta.words.length) + ' words with instances, most used first' +
              (meta.words.length > GALLERY_LIMIT ? ' (the first ' + GALLERY_LIMIT + ' shown)' : '') +
              '; click one to highlight its instances';
    document.getElementById('clear-selection').addEventListener('click', () => {
        if (selected !== NO_SELECTION) select(selected);
    });

    // --- go -----------------------------------------------------------------------------
    applyDrawRanges();
    resize();
    resetView();
    render();
    api.loadMs = performance.now() - t0;
    // For tests and measurements: frames rendered in a continuous loop while the camera turns;
    // with `asMoving` as while the user drags (the moving budget applies).
    api.measureFps = (ms, asMoving = false) => new Promise((resolve) => {
        if (asMoving) { moving = true; applyDrawRanges(); }
        const start = performance.now();
        let n = 0;
        const az0 = controls.getAzimuthalAngle();
        function step(now) {
            if (now - start >= ms) {
                const drawn = api.drawn;
                if (asMoving) { moving = false; applyDrawRanges(); requestRender(); }
                resolve({ frames: n, seconds: (now - start) / 1000, fps: n / ((now - start) / 1000),
                          drawn });
                return;
            }
            const a = az0 + 0.02 * n;
            const offset = camera.position.clone().sub(controls.target);
            const rxy = Math.hypot(offset.x, offset.y);
            camera.position.set(controls.target.x + rxy * Math.sin(a), controls.target.y - rxy * Math.cos(a),
                                camera.position.z);
            camera.lookAt(controls.target);
            renderer.render(scene, camera);
            ++n;
            requestAnimationFrame(step);
        }
        requestAnimationFrame(step);
    });
    api.setFraction = (f) => { fraction = f; applyDrawRanges(); requestRender(); };
    requestAnimationFrame(() => { api.ready = true; });
}

function drawBic(container, history) {
    const NS = 'http://www.w3.org/2000/svg';
    if (!history || history.bic.length === 0) {
        container.textContent = 'no learning history in this file (made by encode or compress)';
        return;
    }
    // Accepted rounds: round 0 (the empty alphabet) and every round that added a word, BIC
    // against |A| (the paper's Fig. 4b; scripts/plot_model.py draws the same).
    const xs = [], ys = [];
    for (let i = 0; i < history.bic.length; ++i) {
        if (history.accepted[i] || history.round[i] === 0) {
            xs.push(history.alphabetSize[i]);
            ys.push(history.bic[i]);
        }
    }
    const W = 300, H = 180, L = 58, R = 8, T = 8, B = 30;
    const x0 = Math.min(...xs), x1 = Math.max(...xs, x0 + 1);
    let y0 = Math.min(...ys), y1 = Math.max(...ys);
    if (y1 <= y0) { y0 -= 1; y1 += 1; }
    const sx = (x) => L + (W - L - R) * (x - x0) / (x1 - x0);
    const sy = (y) => T + (H - T - B) * (1 - (y - y0) / (y1 - y0));
    const svg = document.createElementNS(NS, 'svg');
    svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H);
    svg.id = 'bic-plot';
    const add = (tag, attrs, text) => {
        const e = document.createElementNS(NS, tag);
        for (const k in attrs) e.setAttribute(k, attrs[k]);
        if (text !== undefined) e.textContent = text;
        svg.append(e);
        return e;
    };
    add('rect', { x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#bbb' });
    const fmt = (v) => Math.abs(v) >= 1e5 ? v.toExponential(2) : v.toFixed(0);
    for (const [v, y] of [[y1, T + 4], [y0, H - B]])
        add('text', { x: L - 4, y, 'text-anchor': 'end', 'font-size': 10, fill: '#555' }, fmt(v));
    for (const v of [x0, x1])
        add('text', { x: sx(v), y: H - B + 12, 'text-anchor': 'middle', 'font-size': 10, fill: '#555' }, String(v));
    add('text', { x: L + (W - L - R) / 2, y: H - 4, 'text-anchor': 'middle', 'font-size': 10, fill: '#333' },
        'alphabet size |A|');
    add('text', { x: 10, y: T + (H - T - B) / 2, 'font-size': 10, fill: '#333',
                  transform: 'rotate(-90 10 ' + (T + (H - T - B) / 2) + ')', 'text-anchor': 'middle' }, 'BIC');
    add('polyline', { points: xs.map((x, i) => sx(x) + ',' + sy(ys[i])).join(' '), fill: 'none',
                      stroke: '#1f5fbf', 'stroke-width': 1.5 });
    const last = xs.length - 1;
    add('circle', { cx: sx(xs[last]), cy: sy(ys[last]), r: 3.5, fill: '#e8b000' });
    const note = document.createElement('div');
    note.className = 'count';
    note.textContent = history.bic.length + ' rounds, ' + (xs.length - 1) + ' words accepted; final BIC ' +
                       ys[last].toPrecision(6);
    container.append(svg, note);
}

try {
    main();
} catch (e) {
    fail(e && e.message ? e.message : String(e));
}
