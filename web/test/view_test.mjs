// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// Browser tests of `recur3d view` (ctest: view_browser_test):
//
//   node web/test/view_test.mjs --recur3d build/recur3d --work DIR --artifacts DIR
//
// Makes a model and two compact files (coded directly, and with the model's words) of the
// `tiny` preset with the binary, writes their pages, and opens them in Debian's chromium
// (headless, through playwright-core): each page loads with no console error and no network
// request, the canvas shows the scene, hiding the reconstruction takes its colours off the
// canvas (and showing it again gives the same pixels back), a click on a word of the gallery
// paints its instances in the highlight colour, the decimation slider draws fewer points; a
// compact file's instance points are coloured by word and a click on a word highlights them.
// Screenshots: ARTIFACTS/view.png, view_word.png, view_r3d.png.
// Exit 0 when every check passes, 1 otherwise, 77 (skipped) without chromium or playwright-core.
import { execFileSync } from 'node:child_process';
import { mkdirSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';

import { canvasPixels, launch, loadDependencies, openPage, settle } from './browser.mjs';

function option(name) {
    const i = process.argv.indexOf(name);
    if (i < 0 || !process.argv[i + 1]) {
        console.error('usage: node view_test.mjs --recur3d BIN --work DIR --artifacts DIR');
        process.exit(2);
    }
    return resolve(process.argv[i + 1]);
}
const recur3d = option('--recur3d');
const work = option('--work');
const artifacts = option('--artifacts');

const { chromium, PNG } = await loadDependencies();

let failures = 0;
function check(condition, what, detail) {
    console.log((condition ? 'ok   ' : 'FAIL ') + what + (detail !== undefined ? ': ' + JSON.stringify(detail) : ''));
    if (!condition) ++failures;
}

function run(...args) {
    execFileSync(recur3d, ['--quiet', ...args], { stdio: ['ignore', 'inherit', 'inherit'] });
}

// --- the pages ---------------------------------------------------------------------------
rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });
mkdirSync(artifacts, { recursive: true });
const scene = join(work, 'tiny.h5'), model = join(work, 'tiny_model.h5'), r3d = join(work, 'tiny.r3d');
const viewHtml = join(work, 'view.html'), r3dHtml = join(work, 'view_r3d.html');
const r3dWords = join(work, 'tiny_words.r3d'), r3dWordsHtml = join(work, 'view_r3d_words.html');
// A title that would break the page if it were not escaped.
const title = 'tiny </script><b>bold</b> "double" \'single\' & <!-- comment';
run('simulate', '--preset', 'tiny', '--out', scene);
run('learn', '--input', scene, '--out', model, '--set', 'learning.max_candidates=60');
run('view', '--model', model, '--input', scene, '--out', viewHtml, '--title', title);
run('compress', '--input', scene, '--out', r3d);
run('view', '--model', r3d, '--input', scene, '--out', r3dHtml);
// Instances of the words: the learner's placement keeps them where they do not pay (the default
// placement codes such a scan directly).
run('compress', '--input', scene, '--alphabet', model, '--out', r3dWords, '--set', 'codec.known_alphabet=learner');
run('view', '--model', r3dWords, '--input', scene, '--out', r3dWordsHtml);

const browser = await launch(chromium);
try {
    // --- the model's page ----------------------------------------------------------------
    {
        const { page, requests, errors, warnings, wallMs } = await openPage(browser, viewHtml);
        const state = await page.evaluate(() => ({ ...window.recur3dViewer }));
        check(state.ready && !state.error, 'model page: ready, no error', state.error);
        check(errors.length === 0, 'model page: no console error', errors);
        check(requests.length === 0, 'model page: no network request', requests);
        if (warnings.length) console.log('     (console warnings: ' + JSON.stringify(warnings.slice(0, 5)) + ')');
        console.log('     loaded in ' + wallMs + ' ms (page script ' + state.loadMs.toFixed(0) + ' ms)');
        check(await page.title() === title, 'model page: the title survives escaping', await page.title());
        check(await page.locator('#title').textContent() === title, 'model page: heading equals the title');

        await settle(page);
        const shown = await canvasPixels(page, PNG);
        console.log('     pixels: ' + JSON.stringify(shown));
        check(shown.scene > 0.01 * shown.total, 'scene: more than 1 % of the canvas is not background', shown.scene);
        check(shown.yellow > 200, 'scene: the most frequent word (yellow) is drawn', shown.yellow);
        check(shown.blue > 200, 'scene: other words (blue) are drawn', shown.blue);
        check(shown.highlight === 0, 'scene: nothing highlighted before a click', shown.highlight);
        await page.screenshot({ path: join(artifacts, 'view.png') });

        // Hiding the reconstruction takes yellow and blue off the canvas; the black uncovered
        // points it hid come out; showing it again gives the same picture back.
        await page.click('#layer-reconstruction');
        await settle(page);
        const hidden = await canvasPixels(page, PNG);
        console.log('     without the reconstruction: ' + JSON.stringify(hidden));
        check(hidden.yellow + hidden.blue <= 0.01 * (shown.yellow + shown.blue),
              'hide reconstruction: yellow and blue pixels gone', { before: shown.yellow + shown.blue,
                                                                   after: hidden.yellow + hidden.blue });
        check(hidden.scene < shown.scene, 'hide reconstruction: fewer scene pixels', { before: shown.scene, after: hidden.scene });
        check(hidden.black >= shown.black, 'hide reconstruction: no fewer black (uncovered) pixels',
              { before: shown.black, after: hidden.black });
        await page.click('#layer-reconstruction');
        await settle(page);
        const again = await canvasPixels(page, PNG);
        check(again.yellow === shown.yellow && again.blue === shown.blue && again.scene === shown.scene,
              'show reconstruction again: the same pixels', { again, shown });

        // The original layer (hidden at first) adds height-coloured points.
        await page.click('#layer-original');
        await settle(page);
        const withOriginal = await canvasPixels(page, PNG);
        check(withOriginal.other > shown.other, 'show original: height-coloured pixels appear',
              { before: shown.other, after: withOriginal.other });
        await page.click('#layer-original');
        await settle(page);

        // A click on the most used word highlights its instances in the highlight colour.
        const tiles = await page.locator('#gallery .word').count();
        check(tiles > 0, 'gallery: word tiles', tiles);
        const first = page.locator('#gallery .word').first();
        const wordId = Number(await first.getAttribute('data-word'));
        await first.click();
        await settle(page);
        const picked = await canvasPixels(page, PNG);
        const selected = await page.evaluate(() => ({ word: window.recur3dViewer.selectedWord,
                                                      overlay: window.recur3dViewer.overlayPoints }));
        console.log('     word ' + wordId + ' selected: ' + JSON.stringify(picked) + ' ' + JSON.stringify(selected));
        check(selected.word === wordId && selected.overlay > 0, 'gallery click: the word is selected', selected);
        check(picked.highlight > 100, 'gallery click: its instances are drawn in the highlight colour', picked.highlight);
        check(picked.yellow < shown.yellow, 'gallery click: the most used word\'s yellow turns highlight',
              { before: shown.yellow, after: picked.yellow });
        check(await first.evaluate((el) => el.classList.contains('selected')), 'gallery click: the tile is marked');
        await page.screenshot({ path: join(artifacts, 'view_word.png') });
        await first.click();  // again: cleared
        await settle(page);
        const cleared = await canvasPixels(page, PNG);
        check(cleared.highlight === 0 && cleared.yellow === shown.yellow, 'second click: highlight cleared',
              { highlight: cleared.highlight, yellow: cleared.yellow });

        // Decimation draws fewer points.
        await page.locator('#decimate').fill('0');
        await settle(page);
        const sparse = await canvasPixels(page, PNG);
        const drawn = await page.evaluate(() => window.recur3dViewer.drawn);
        check(sparse.scene < 0.5 * shown.scene, 'decimation at 0.1 %: far fewer scene pixels',
              { before: shown.scene, after: sparse.scene, drawn });
        await page.locator('#decimate').fill('100');

        // The BIC curve and the metrics.
        const bicPoints = await page.locator('#bic-plot polyline').getAttribute('points');
        check(bicPoints && bicPoints.trim().split(/\s+/).length >= 2, 'BIC curve drawn');
        const rows = await page.locator('#metrics tr').count();
        check(rows >= 10, 'metrics table', rows);
        await page.close();
    }

    // --- the compact file's page ---------------------------------------------------------
    {
        const { page, requests, errors } = await openPage(browser, r3dHtml);
        const state = await page.evaluate(() => ({ ...window.recur3dViewer }));
        check(state.ready && !state.error, 'r3d page: ready, no error', state.error);
        check(errors.length === 0, 'r3d page: no console error', errors);
        check(requests.length === 0, 'r3d page: no network request', requests);
        await settle(page);
        const shown = await canvasPixels(page, PNG);
        console.log('     pixels: ' + JSON.stringify(shown));
        check(shown.green + shown.yellow + shown.blue > 500, 'r3d page: decoded points drawn', shown);
        await page.click('#layer-reconstruction');
        await settle(page);
        const hidden = await canvasPixels(page, PNG);
        check(hidden.green + hidden.yellow + hidden.blue === 0, 'r3d page: hiding the decoded points removes them',
              hidden);
        await page.click('#layer-reconstruction');
        await page.screenshot({ path: join(artifacts, 'view_r3d.png') });
        await page.close();
    }

    // --- a compact file with word instances: decoded points coloured by word ---------------
    {
        const { page, requests, errors } = await openPage(browser, r3dWordsHtml);
        const state = await page.evaluate(() => ({ ...window.recur3dViewer }));
        check(state.ready && !state.error && errors.length === 0 && requests.length === 0,
              'r3d words page: ready, no console error, no request', { error: state.error, errors, requests });
        await settle(page);
        const shown = await canvasPixels(page, PNG);
        console.log('     pixels: ' + JSON.stringify(shown));
        check(shown.yellow > 100 && shown.blue + shown.green > 100,
              'r3d words page: instance points yellow (most frequent word) and blue or green', shown);
        const tiles = await page.locator('#gallery .word').count();
        check(tiles > 0, 'r3d words page: word tiles', tiles);
        if (tiles > 0) {
            await page.locator('#gallery .word').first().click();
            await settle(page);
            const picked = await canvasPixels(page, PNG);
            check(picked.highlight > 100, 'r3d words page: a click highlights the word', picked.highlight);
        }
        await page.close();
    }
} finally {
    await browser.close();
}
console.log(failures === 0 ? 'all checks passed' : failures + ' check(s) failed');
console.log('screenshots: ' + join(artifacts, 'view.png') + ', ' + join(artifacts, 'view_word.png') + ', ' +
            join(artifacts, 'view_r3d.png'));
process.exit(failures === 0 ? 0 : 1);
