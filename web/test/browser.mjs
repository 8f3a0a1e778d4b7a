// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// What the browser tests and the measurement share: Debian's chromium through playwright-core
// (Playwright's own browser download cannot work here), a page opened offline with every
// request outside file:/data:/blob: refused and recorded, console errors collected, and the
// canvas read back as pixels.
import { existsSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

export const CHROMIUM = process.env.RECUR3D_CHROMIUM || '/usr/bin/chromium';

// Exit code ctest counts as "skipped" (SKIP_RETURN_CODE in web/CMakeLists.txt).
export const SKIP = 77;

// playwright-core and pngjs from web/node_modules, or a skip with the reason.
export async function loadDependencies() {
    if (!existsSync(CHROMIUM)) {
        console.log('SKIPPED: no chromium at ' + CHROMIUM +
                    ' (Debian package chromium; scripts/setup.sh installs it, or set RECUR3D_CHROMIUM)');
        process.exit(SKIP);
    }
    try {
        const { chromium } = await import('playwright-core');
        const { PNG } = await import('pngjs');
        return { chromium, PNG };
    } catch (e) {
        console.log('SKIPPED: playwright-core or pngjs missing from web/node_modules (run `npm ci ' +
                    '--prefix web`; scripts/setup.sh does): ' + e.message);
        process.exit(SKIP);
    }
}

// Flags as the machine notes give them: no sandbox (root), no background networking (the
// machine's network is closed), WebGL on SwiftShader (no GPU).
export async function launch(chromium) {
    return chromium.launch({
        executablePath: CHROMIUM,
        headless: true,
        args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
               '--disable-quic', '--no-first-run', '--disable-background-networking',
               '--disable-component-update', '--disable-sync', '--disable-dev-shm-usage'],
    });
}

const LOCAL = /^(file|data|blob):/;

// Opens `file` in a new context; returns { page, context, requests, errors, warnings }.
export async function openPage(browser, file, { width = 1280, height = 800, timeoutMs = 120000 } = {}) {
    const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1 });
    const requests = [], errors = [], warnings = [];
    await context.route('**/*', (route) => {
        const url = route.request().url();
        if (LOCAL.test(url)) return route.continue();
        requests.push(url);
        return route.abort();
    });
    const page = await context.newPage();
    page.on('request', (r) => { if (!LOCAL.test(r.url()) && !requests.includes(r.url())) requests.push(r.url()); });
    page.on('console', (m) => {
        if (m.type() === 'error') errors.push(m.text());
        else if (m.type() === 'warning') warnings.push(m.text());
    });
    page.on('pageerror', (e) => errors.push(String(e)));
    const t0 = Date.now();
    await page.goto(pathToFileURL(file).href, { timeout: timeoutMs });
    await page.waitForFunction(() => window.recur3dViewer && (window.recur3dViewer.ready || window.recur3dViewer.error),
                               null, { timeout: timeoutMs, polling: 50 });
    const wallMs = Date.now() - t0;
    return { page, context, requests, errors, warnings, wallMs };
}

// Two animation frames: whatever the last input changed has been drawn.
export async function settle(page) {
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

// Pixel classes of the canvas (the page's exact colours, points drawn without antialiasing).
export const COLOURS = {
    yellow: [255, 210, 0],
    blue: [40, 110, 230],
    black: [0, 0, 0],
    highlight: [230, 0, 140],
    green: [20, 150, 110],
};

export async function canvasPixels(page, PNG) {
    const png = PNG.sync.read(await page.locator('#scene').screenshot());
    const counts = { total: png.width * png.height, background: 0, other: 0 };
    for (const k in COLOURS) counts[k] = 0;
    const d = png.data;
    for (let i = 0; i < d.length; i += 4) {
        const r = d[i], g = d[i + 1], b = d[i + 2];
        if (r >= 250 && g >= 250 && b >= 250) { ++counts.background; continue; }
        let hit = 'other';
        for (const k in COLOURS) {
            const c = COLOURS[k];
            if (Math.abs(r - c[0]) <= 12 && Math.abs(g - c[1]) <= 12 && Math.abs(b - c[2]) <= 12) { hit = k; break; }
        }
        ++counts[hit];
    }
    counts.scene = counts.total - counts.background;
    return counts;
}
