// The page in Debian's Chromium, headless, driven by playwright-core: it loads with no console
// error; its scripted press gives the host's forces bit for bit (the golden row); its clock
// runs a tick for each millisecond of page time and counts as dropped what a stall leaves
// behind; a coupling above the ceiling shows the kernel's refusal and the page runs on; a
// screenshot of the pressed lobe (out/pressed.png) shows the lobe and the contact patch.
// The page's time is playwright's fake clock, so nothing here depends on how fast the
// machine is. Writes what it measured to out/report.txt. Run by web/check.sh after build.sh.
import { chromium } from "playwright-core";
import { createServer } from "node:http";
import { readFileSync, mkdirSync, writeFileSync } from "node:fs";
import { extname, join, dirname } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const dist = join(here, "dist");
const out = join(here, "out");
mkdirSync(out, { recursive: true });
const golden = readFileSync(join(here, "../host-tests/golden/hashes.txt"), "utf8")
  .split("\n")
  .find((l) => l.startsWith("hash proxy_forces position_verlet "))
  .split(" ")[3];

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };
const server = createServer((req, res) => {
  const path = join(dist, req.url === "/" ? "index.html" : req.url.slice(1));
  try {
    const body = readFileSync(path);
    res.writeHead(200, { "content-type": types[extname(path)] || "application/octet-stream" });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const url = `http://127.0.0.1:${server.address().port}/`;

const failures = [];
const report = [];
const check = (ok, what) => {
  report.push(`${ok ? "ok" : "FAILED"}: ${what}`);
  if (!ok) failures.push(what);
};
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const stats = () => page.evaluate(() => window.springmesh.stats());
let page;

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox"],
});
try {
  page = await browser.newPage({ viewport: { width: 1320, height: 720 } });
  // Page time stands still but for runFor and fastForward.
  await page.clock.install({ time: 0 });
  await page.clock.pauseAt(1000);
  const errors = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  // Loading is promises, not timers: it needs no page time, only real time to fetch.
  for (let waited = 0; !(await page.evaluate(() => window.springmesh && window.springmesh.ready)); waited += 50) {
    if (waited > 20000) throw new Error("the page was not ready in 20 s");
    await sleep(50);
  }

  const press = await page.evaluate(() => window.springmesh.press());
  check(press.hash === golden, `the page's scripted press: ${press.ticks} ticks, forces hash ${press.hash}, the host's golden row ${golden}`);

  // The clock at the default 1 ms step, the tool clear of the lobe: 3 s of frames run a
  // tick for each millisecond, none dropped. Frames come every 16 ms, so a window's count is
  // 3000 to a frame's worth; at each frame, ticks run and dropped are the milliseconds passed.
  const kept = (t) => t.ticks + t.behind === Math.floor(t.elapsedMs / (t.dt * 1e3));
  const a = await stats();
  await page.clock.runFor(3000);
  const b = await stats();
  const ticks = b.ticks - a.ticks;
  const frames = b.frames - a.frames;
  check(
    b.behind === 0 && kept(b) && Math.abs(ticks - 3000) <= 17,
    `the clock: 3000 ms of page time ran ${ticks} ticks of ${b.dt * 1e3} ms over ${frames} frames (${(ticks / frames).toFixed(1)} sub-steps a frame), ${b.behind} dropped`,
  );
  // A stall of 500 ms: the next frame runs 100 ms of ticks and drops the rest, counted.
  await page.clock.fastForward(500);
  const s = await stats();
  const dropped = s.behind - b.behind;
  check(
    s.lastSubsteps === 100 && Math.abs(dropped - 400) <= 17 && kept(s),
    `a 500 ms stall: the next frame ran ${s.lastSubsteps} ticks and dropped ${dropped}`,
  );

  // The mouse: a drag moves the tool across the lobe, the wheel moves it in.
  const box = await page.locator("#view").boundingBox();
  const before = await page.evaluate(() => window.springmesh.target());
  await page.mouse.move(box.x + 320, box.y + 240);
  await page.mouse.down();
  await page.mouse.move(box.x + 372, box.y + 240, { steps: 5 });
  await page.mouse.up();
  await page.mouse.wheel(0, 100);
  await page.mouse.wheel(0, 100);
  const after = await page.evaluate(() => window.springmesh.target());
  const moved = Math.hypot(after.x - before.x, after.y - before.y);
  check(
    moved > 5e-3 && after.depth > before.depth,
    `the mouse: a 52 px drag moved the tool ${(moved * 1e3).toFixed(1)} mm, two wheel steps ${((after.depth - before.depth) * 1e3).toFixed(1)} mm in`,
  );

  // Pressed 6 mm at the lobe's top, given time to settle into it.
  await page.evaluate(() => window.springmesh.setTool(0, 0, 6e-3));
  await page.clock.runFor(1500);
  const force = await page.evaluate(() => window.springmesh.force());
  check(force[2] > 0.01 && force.every(Number.isFinite), `pressed 6 mm: device force ${force.map((f) => f.toFixed(4)).join(", ")} N`);
  const png = await page.locator("#view").screenshot({ path: join(out, "pressed.png") });
  // The screenshot, decoded by the browser: the lobe covers the canvas's middle, and the
  // contact patch (red, the page's colour for the coupled triangles) is drawn.
  const seen = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement("canvas");
    [c.width, c.height] = [img.width, img.height];
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let lobe = 0, patch = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, bl] = [d[i], d[i + 1], d[i + 2]];
      if (r < 250 || gr < 250 || bl < 250) lobe += 1;
      if (r > 120 && gr < 40 && bl < 40) patch += 1;
    }
    return { pixels: d.length / 4, lobe, patch };
  }, png.toString("base64"));
  check(seen.lobe > 0.15 * seen.pixels, `screenshot: the lobe covers ${((100 * seen.lobe) / seen.pixels).toFixed(1)}% of it`);
  check(seen.patch > 200, `screenshot: the contact patch drawn in ${seen.patch} pixels`);

  // A coupling above the ceiling: the kernel's refusal, in words, and the page runs on.
  await page.fill("#coupling", "100000");
  await page.click("#apply");
  await page.clock.runFor(300);
  const refusal = await page.evaluate(() => window.springmesh.refusal());
  const c = await stats();
  await page.clock.runFor(500);
  const d = await stats();
  check(/coupling stiffer than the [0-9.]+ N\/m this step takes/.test(refusal), `refusal shown: "${refusal}"`);
  check(kept(d) && Math.abs(d.ticks - c.ticks - 500) <= 17, `after the refusal the page runs on: ${d.ticks - c.ticks} ticks in 500 ms of page time`);
  check(errors.length === 0, `console errors: ${errors.length}${errors.length ? ": " + errors.join("; ") : ""}`);
} finally {
  await browser.close();
  server.close();
}
writeFileSync(join(out, "report.txt"), report.join("\n") + "\n");
console.log(report.join("\n"));
if (failures.length) {
  console.error(`${failures.length} failed`);
  process.exit(1);
}
console.log("web: 0 failures");
