// viewer.browser: the HTML viewer that a run writes into DIR/view/, opened from file:// in
// headless Debian Chromium driven by playwright-core (no browser download). Makes a tiny
// webdataset-layout dataset with the real binary (so images come from view/img/, extracted
// from the shards), then checks: every grid image loaded; a click opens the sample; the
// landmark canvas has each drawn landmark's visibility colour at its annotated position
// (scaled to the canvas) and nothing but the dots is drawn; toggles remove exactly what they name; the overlays load at the
// sample's size. Writes a screenshot to $VW_OUT/viewer.png.
// A missing chromium or playwright-core fails the test: tools/install-deps.sh installs both.
"use strict";
const fs = require("fs");
const path = require("path");
const { spawnSync } = require("child_process");

let failures = 0;
function check(cond, msg) {
  if (!cond) { console.error("CHECK failed: " + msg); failures++; }
}
function fatal(msg) { console.error("FAIL: " + msg); process.exit(1); }

const bin = process.env.SPHEAR_BIN, src = process.env.SPHEAR_SOURCE_DIR;
if (!bin || !src) { // run by hand, outside ctest: skipped (77), never a guessed path
  console.log("SKIP: SPHEAR_BIN and SPHEAR_SOURCE_DIR must be set (run through ctest)");
  process.exit(77);
}
const chromiumPath = process.env.VW_CHROMIUM || "/usr/bin/chromium";
if (!fs.existsSync(chromiumPath)) fatal(chromiumPath + " is missing: run tools/install-deps.sh (Debian package chromium)");
let pw;
try {
  const paths = [path.join(src, "node_modules"), ...(process.env.NODE_PATH || "").split(":").filter(Boolean)];
  pw = require(require.resolve("playwright-core", { paths }));
} catch (e) {
  fatal("playwright-core is missing: run tools/install-deps.sh (npm ci): " + e.message);
}

const out = process.env.VW_OUT || path.join(process.cwd(), "test_viewer");
const dir = path.join(out, "wds");
fs.rmSync(dir, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const N = 3;
function run(args) {
  const r = spawnSync(bin, args, { encoding: "utf8" });
  if (r.status !== 0) fatal(bin + " " + args.join(" ") + " exited " + r.status + ":\n" + r.stderr);
  return r;
}
run([path.join(src, "recipes/quickstart.toml"), "-n", String(N), "-o", dir, "--set", "image.width=96",
  "--set", "image.height=96", "--set", "image.spp=2", "--set", "dataset.layout=webdataset",
  "--set", "dataset.shard_size=2", "--set", "outputs.depth=true"]);
run(["view", dir, "--html"]);

const prefix = "window.SPHEAR_DATA = ";
const js = fs.readFileSync(path.join(dir, "view/data.js"), "utf8");
check(js.startsWith(prefix), "data.js starts with the global's assignment");
const data = JSON.parse(js.slice(prefix.length).replace(/;\s*$/, ""));
check(data.samples.length === N, "data.js has " + N + " samples, got " + data.samples.length);
const VIS = data.vis_colours;

(async () => {
  const browser = await pw.chromium.launch({ executablePath: chromiumPath, args: ["--no-sandbox"] });
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") pageErrors.push(m.text()); });
  await page.goto("file://" + path.join(dir, "view/index.html"));

  // grid: N images, all decoded
  await page.waitForFunction(() => [...document.querySelectorAll("#grid img")].every((i) => i.complete), null, { timeout: 30000 });
  const widths = await page.$$eval("#grid img", (imgs) => imgs.map((i) => i.naturalWidth));
  console.log("grid images naturalWidth:", widths.join(" "));
  check(widths.length === N, "grid shows " + N + " images, got " + widths.length);
  check(widths.every((w) => w === 96), "every grid image loaded at 96 px");

  // open the second sample
  const k = 1, s = data.samples[k];
  await page.click(`#grid figure[data-id="${s.id}"]`);
  await page.waitForSelector("#detail:not([hidden])");
  const info = await page.$eval("#lm", (c) => ({ id: c.dataset.id, scale: Number(c.dataset.scale), w: c.width, h: c.height }));
  check(info.id === s.id, "the click opened sample " + s.id + ", got " + info.id);
  check(info.w === Math.round(s.width * info.scale) && info.h === Math.round(s.height * info.scale),
    "canvas is the image scaled by " + info.scale);
  const pixels = () => page.$eval("#lm", (c) => Array.from(c.getContext("2d").getImageData(0, 0, c.width, c.height).data));
  const at = (px, x, y) => px.slice(4 * (y * info.w + x), 4 * (y * info.w + x) + 4);
  const same = (a, c) => a[0] === c[0] && a[1] === c[1] && a[2] === c[2] && a[3] === 255;

  // every drawn landmark: its centre pixel has its visibility colour (or that of another
  // landmark whose centre is the same pixel)
  function checkCentres(px, shown, what) {
    const byPixel = new Map();
    s.landmarks_2d.forEach(([u, v], i) => {
      if (!shown(i)) return;
      const key = Math.floor(u * info.scale) + "," + Math.floor(v * info.scale);
      (byPixel.get(key) || byPixel.set(key, []).get(key)).push(VIS[s.visibility[i]]);
    });
    let ok = 0, bad = 0;
    for (const [key, cols] of byPixel) {
      const [x, y] = key.split(",").map(Number);
      const p = at(px, x, y);
      if (cols.some((c) => same(p, c))) ok++;
      else { if (bad < 5) console.error(what + ": pixel " + key + " is " + p + ", expected one of " + JSON.stringify(cols)); bad++; }
    }
    console.log(what + ": " + ok + " landmark centres right, " + bad + " wrong");
    check(ok > 0 && bad === 0, what + ": landmark colours at the annotated positions");
    return ok;
  }
  // exactly the dots are lit: squares of side 2r+1 (r = 2 from scale 3 up, else 1) around
  // the shown landmarks, nothing else
  function checkCoverage(px, shown, what) {
    const r = info.scale >= 3 ? 2 : 1, cover = new Uint8Array(info.w * info.h);
    s.landmarks_2d.forEach(([u, v], i) => {
      if (!shown(i)) return;
      const cx = Math.floor(u * info.scale), cy = Math.floor(v * info.scale);
      for (let y = cy - r; y <= cy + r; y++)
        for (let x = cx - r; x <= cx + r; x++)
          if (x >= 0 && y >= 0 && x < info.w && y < info.h) cover[y * info.w + x] = 1;
    });
    let stray = 0, missing = 0;
    for (let q = 0; q < cover.length; q++) {
      const lit = px[4 * q + 3] !== 0;
      if (lit && !cover[q]) stray++;
      if (!lit && cover[q]) missing++;
    }
    check(stray === 0 && missing === 0, what + ": " + stray + " lit pixels outside the dots, " + missing + " dot pixels unlit");
  }
  const inImage = (i) => s.visibility[i] <= 2;
  const nVis = [0, 1, 2, 3].map((v) => s.visibility.filter((x) => x === v).length);
  console.log("sample " + s.id + " visibility counts:", nVis.join(" "));
  check(nVis[0] > 100, "the sample has visible landmarks");
  let px = await pixels();
  checkCentres(px, inImage, "all landmarks");
  checkCoverage(px, inImage, "all landmarks");
  check(await page.$eval("#lm", (c) => Number(c.dataset.drawn)) === nVis[0] + nVis[1] + nVis[2],
    "every landmark inside the image is drawn, outside ones are not");

  // landmarks off: the canvas is empty
  await page.click("#t-lm");
  px = await pixels();
  check(px.every((v, i) => i % 4 !== 3 || v === 0), "landmarks toggled off leave the canvas transparent");
  await page.click("#t-lm");

  // visible off: no green pixel anywhere, the hidden ones keep their colours
  await page.click("#t-vis-0");
  px = await pixels();
  let green = 0;
  for (let i = 0; i < px.length; i += 4) if (same(px.slice(i, i + 4), VIS[0])) green++;
  check(green === 0, "with 'visible' off no pixel is green, got " + green);
  const hidden = (i) => s.visibility[i] === 1 || s.visibility[i] === 2;
  if (nVis[1] + nVis[2] > 0) checkCentres(px, hidden, "hidden landmarks");
  checkCoverage(px, hidden, "hidden landmarks");
  await page.click("#t-vis-0");

  // one group only: exactly its landmarks are drawn
  const g = "lips_outer", members = new Set(data.landmark_groups[g]);
  check(members.size > 0, "labels.json has group " + g);
  await page.click("#t-grp-all");
  await page.click("#t-grp-" + g);
  const drawn = await page.$eval("#lm", (c) => Number(c.dataset.drawn));
  const want = [...members].filter(inImage).length;
  check(drawn === want, g + " alone draws its " + want + " landmarks, drew " + drawn);
  px = await pixels();
  checkCentres(px, (i) => members.has(i) && inImage(i), g);
  checkCoverage(px, (i) => members.has(i) && inImage(i), g);
  await page.click("#t-grp-all");

  // overlays load at the sample's size and are shown only when toggled
  for (const o of ["seg", "tmpl", "depth"]) {
    check(await page.$eval("#ov-" + o, (i) => i.hidden), o + " overlay hidden before its toggle");
    await page.click("#t-" + o);
    await page.waitForFunction((id) => document.getElementById(id).complete, "ov-" + o);
    const r = await page.$eval("#ov-" + o, (i) => ({ hidden: i.hidden, nw: i.naturalWidth, nh: i.naturalHeight }));
    check(!r.hidden && r.nw === s.width && r.nh === s.height, o + " overlay shown at " + s.width + " px, got " + JSON.stringify(r));
    if (o !== "seg") await page.click("#t-" + o);
  }
  const params = await page.$eval("#params", (p) => p.textContent);
  check(params.includes("yaw_deg") && params.includes("head."), "the panel shows head pose and params");

  const shot = path.join(out, "viewer.png");
  await page.screenshot({ path: shot, fullPage: true });
  console.log("screenshot: " + shot);
  check(pageErrors.length === 0, "no page errors: " + pageErrors.join("; "));
  await browser.close();
  if (failures) { console.error(failures + " check(s) failed"); process.exit(1); }
  console.log("viewer.browser: ok");
})().catch((e) => fatal(e.stack || String(e)));
