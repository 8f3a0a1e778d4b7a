// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Opens pages of `recur3d view` offline in headless chromium and saves a screenshot of each:
//
//   node web/test/shot.mjs PAGE.html OUT.png [PAGE2.html OUT2.png ...] [--word] [--original]
//
// --word clicks the most used word of the gallery first, --original shows the original layer.
// Prints per page the load time, the canvas pixel classes and any console error or request;
// exit 1 if a page had an error or made a request.
import { launch, loadDependencies, openPage, settle, canvasPixels } from './browser.mjs';

const { chromium, PNG } = await loadDependencies();
const flags = process.argv.filter((a) => a.startsWith('--'));
const files = process.argv.slice(2).filter((a) => !a.startsWith('--'));
const browser = await launch(chromium);
let bad = 0;
try {
    for (let i = 0; i + 1 < files.length; i += 2) {
        const { page, errors, requests, wallMs } = await openPage(browser, files[i], { timeoutMs: 300000 });
        const state = await page.evaluate(() => ({ ...window.recur3dViewer }));
        if (flags.includes('--original')) await page.click('#layer-original');
        const tiles = await page.locator('#gallery .word').count();  // none: a file without words
        if (flags.includes('--word') && tiles > 0) await page.locator('#gallery .word').first().click();
        await settle(page);
        const pixels = await canvasPixels(page, PNG);
        await page.screenshot({ path: files[i + 1] });
        const ok = !state.error && errors.length === 0 && requests.length === 0;
        if (!ok) ++bad;
        console.log(JSON.stringify({ page: files[i], screenshot: files[i + 1], ok, error: state.error, errors, requests,
                                     load_wall_ms: wallMs, load_script_ms: Math.round(state.loadMs), drawn: state.drawn, words: tiles,
                                     pixels }));
        await page.close();
    }
} finally {
    await browser.close();
}
process.exit(bad ? 1 : 0);
