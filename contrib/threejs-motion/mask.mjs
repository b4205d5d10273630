// Runner for mode `mask`: one PNG per case.
//   node mask.mjs --model ../../main/assets/Fox.glb --cases Walk@0,Walk@0.4,rest@0 --size 256
//                 --frame clip|bounds --out three [--gl angle]
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { startServer } from './server.mjs';

const args = { model: '', cases: 'rest@0', size: '256', frame: 'clip', fps: '24', out: 'three', gl: 'angle', chromium: '/usr/bin/chromium' };
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i += 2) {
  const k = argv[i].replace(/^--/, '');
  if (!(k in args) || argv[i + 1] === undefined) { console.error(`mask.mjs: bad option ${argv[i]}`); process.exit(2); }
  args[k] = argv[i + 1];
}
const model = path.resolve(args.model);
const GL = { angle: ['--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'], legacy: ['--use-gl=swiftshader', '--enable-unsafe-swiftshader'] };
fs.mkdirSync(args.out, { recursive: true });
const { server, port } = await startServer({ modelRoots: [path.dirname(model)] });
const udd = fs.mkdtempSync(path.join(os.tmpdir(), 'inkgraph-peer-mask-'));
const ctx = await chromium.launchPersistentContext(udd, {
  executablePath: args.chromium, headless: true, viewport: { width: 1024, height: 1024 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--ignore-gpu-blocklist', ...GL[args.gl]],
});
let ok = true;
try {
  for (const c of args.cases.split(',')) {
    const [clip, t] = c.split('@');
    const page = await ctx.newPage();
    const logs = [];
    page.on('console', (m) => logs.push(`${m.type()}: ${m.text()}`));
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    const qs = new URLSearchParams({ model: `/models/0/${encodeURIComponent(path.basename(model))}`, clip: clip === 'rest' ? '' : clip, t, size: args.size, frame: args.frame, fps: args.fps });
    await page.goto(`http://127.0.0.1:${port}/mask.html?${qs}`, { waitUntil: 'load' });
    await page.waitForFunction(() => window.__mask !== undefined, null, { timeout: 30000 });
    const r = await page.evaluate(() => window.__mask, null, { timeout: 120000 });
    if (r.ok) {
      const png = path.join(args.out, `three_${clip}_${t}_${args.frame}.png`);
      fs.writeFileSync(png, Buffer.from(r.png.split(',')[1], 'base64'));
      fs.writeFileSync(png.replace(/\.png$/, '.json'), JSON.stringify({ ...r, png }, null, 1));
      console.log('MASK ' + JSON.stringify({ clip, t, png, three: r.three, window: r.window, dur: r.clipDuration, n: r.nFramePoints, glError: r.glError }));
    } else { ok = false; console.log('MASK_FAIL ' + JSON.stringify({ clip, t, error: r.error, logs })); }
    await page.close();
  }
} finally { await ctx.close(); server.close(); fs.rmSync(udd, { recursive: true, force: true }); }
process.exit(ok ? 0 : 1);
