// bench/facemesh/bench.js: how far Google's FaceMesh lands from our landmarks_2d.
//
// A bench, not a test: it needs Chromium (Debian `chromium`) and the npm packages
// @mediapipe/face_mesh and playwright-core. Usage:
//     node bench/facemesh/bench.js DATASET_DIR [--out DIR] [--worst K] [--json FILE]
// DATASET_DIR is a dataset in the `files` layout (docs/dataset.md). Every image is drawn into a
// canvas through a 1.5 px Gaussian blur (CSS blur(): the radius is the standard deviation; it
// suppresses path-tracing noise FaceMesh was never trained on), then FaceMesh (refineLandmarks:
// true, 478 points, reset before each image so no tracking state carries over) runs on it in
// headless Chromium. Files come from a loopback http server (no network). Of the faces found,
// the one nearest to ours is matched (below); NME is the mean point distance over OUR 33-263 distance
// (%), over all 478 points, the iBUG-68 subset (labels.json's ibug68_blend applied to both), the
// iris, FaceMesh's index groups (oval, eyes, brows, lips, nose), per head-yaw bin and per
// Fitzpatrick type. The worst samples get an overlay (ours green, FaceMesh red) in --out.
// Detections are cached in --out/detections.json by image name and size+mtime, so a second run
// on the same images (--images DIR: e.g. annotations moved to another landmark table by
// tools/landmark-triangulate/reproject.py) only recomputes the table. The FaceMesh package is
// $FM_PACKAGE_DIR, else bench/facemesh/node_modules/@mediapipe/face_mesh (run.sh installs the
// pinned 0.4.1633559619 there: the 0.4.1657299874 the model build reads geometry from aborts in
// Chromium's graph set-up, TensorsToDetectionsCalculator "options_.has_num_classes()").
// Matching: of up to 3 faces the one nearest ours; a face whose mean error exceeds one
// inter-ocular distance is counted as not detected.
"use strict";
const fs = require("fs");
const path = require("path");
const http = require("http");

const args = process.argv.slice(2);
function opt(name, def) {
  const i = args.indexOf(name);
  if (i < 0) return def;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
}
const outDir = opt("--out", null);
const worstK = parseInt(opt("--worst", "5"), 10);
const jsonOut = opt("--json", null);
const imagesOpt = opt("--images", null);
if (args.length !== 1) {
  console.error("usage: node bench/facemesh/bench.js DATASET_DIR [--out DIR] [--worst K] [--json FILE] [--images DIR]\n" +
    "  (--out defaults to DATASET_DIR/facemesh_bench; --json writes per-sample figures and FaceMesh's points)");
  process.exit(2);
}
const dataDir = args[0];
const annDir = path.join(dataDir, "annotations");
const imgDir = imagesOpt || path.join(dataDir, "images");
const root = path.resolve(__dirname, "../..");
const fmDir = process.env.FM_PACKAGE_DIR || path.join(__dirname, "node_modules/@mediapipe/face_mesh");
const chromiumPath = process.env.FM_CHROMIUM || "/usr/bin/chromium";
const out = outDir || path.join(dataDir, "facemesh_bench");
fs.mkdirSync(out, { recursive: true });
for (const [p, what] of [[annDir, "annotations/"], [imgDir, "images/"], [fmDir, "@mediapipe/face_mesh (npm ci)"], [chromiumPath, "chromium (apt-get install chromium)"]])
  if (!fs.existsSync(p)) { console.error("bench/facemesh: missing " + p + " (" + what + ")"); process.exit(2); }
let pw;
try { pw = require(path.join(root, "node_modules/playwright-core")); } catch (e) { console.error("bench/facemesh: playwright-core missing (npm ci)"); process.exit(2); }

// FaceMesh's standard index groups (face_mesh_connections: FACEMESH_FACE_OVAL, _LEFT/RIGHT_EYE,
// _LEFT/RIGHT_EYEBROW, _LIPS come from face_mesh.js in the page; _NOSE is the Python package's).
const NOSE_EDGES = [[168, 6], [6, 197], [197, 195], [195, 5], [5, 4], [4, 1], [1, 19], [19, 94], [94, 2], [98, 97],
  [97, 2], [2, 326], [326, 327], [327, 294], [294, 278], [278, 344], [344, 440], [440, 275], [275, 4], [4, 45],
  [45, 220], [220, 115], [115, 48], [48, 64], [64, 98]];

const PAGE = `<!doctype html><html><body><canvas id="c"></canvas>
<script src="/fm/face_mesh.js"></script>
<script>
const fm = new FaceMesh({locateFile: (f) => "/fm/" + f});
fm.setOptions({maxNumFaces: 3, refineLandmarks: true, minDetectionConfidence: 0.5, minTrackingConfidence: 0.5});
let pending = null;
fm.onResults((r) => { if (pending) { const p = pending; pending = null; p(r); } });
function loadImg(url) { return new Promise((ok, bad) => { const im = new Image(); im.onload = () => ok(im); im.onerror = () => bad(new Error("cannot load " + url)); im.src = url; }); }
function uniq(conns) { const s = new Set(); for (const c of conns) { s.add(c[0]); s.add(c[1]); } return [...s].sort((a, b) => a - b); }
window.groups = () => ({oval: uniq(FACEMESH_FACE_OVAL), eyes: uniq(FACEMESH_LEFT_EYE.concat(FACEMESH_RIGHT_EYE)),
  brows: uniq(FACEMESH_LEFT_EYEBROW.concat(FACEMESH_RIGHT_EYEBROW)), lips: uniq(FACEMESH_LIPS)});
window.detect = async (url, blurPx, reset) => {
  const im = await loadImg(url);
  const c = document.getElementById("c");
  c.width = im.naturalWidth; c.height = im.naturalHeight;
  const g = c.getContext("2d");
  g.filter = blurPx > 0 ? "blur(" + blurPx + "px)" : "none";
  g.drawImage(im, 0, 0);
  g.filter = "none";
  if (reset) fm.reset();
  const res = await new Promise((ok) => { pending = ok; fm.send({image: c}); });
  const faces = (res.multiFaceLandmarks || []).map((f) => f.map((p) => [p.x * c.width, p.y * c.height]));
  return {w: c.width, h: c.height, faces};
};
window.overlay = async (url, ours, theirs, scale) => {
  const im = await loadImg(url);
  const c = document.createElement("canvas");
  c.width = im.naturalWidth * scale; c.height = im.naturalHeight * scale;
  const g = c.getContext("2d");
  g.imageSmoothingEnabled = true;
  g.drawImage(im, 0, 0, c.width, c.height);
  const dot = (p, col) => { g.fillStyle = col; g.fillRect(p[0] * scale - 1, p[1] * scale - 1, 2, 2); };
  if (theirs) { g.strokeStyle = "rgba(255,255,0,0.6)"; g.lineWidth = 1; g.beginPath();
    for (let i = 0; i < ours.length; i++) { g.moveTo(ours[i][0] * scale, ours[i][1] * scale); g.lineTo(theirs[i][0] * scale, theirs[i][1] * scale); }
    g.stroke(); theirs.forEach((p) => dot(p, "#ff3030")); }
  ours.forEach((p) => dot(p, "#30ff30"));
  return c.toDataURL("image/png");
};
</script></body></html>`;

function serve() {
  const types = { ".js": "text/javascript", ".wasm": "application/wasm", ".png": "image/png", ".jpg": "image/jpeg", ".html": "text/html" };
  const srv = http.createServer((req, res) => {
    const u = decodeURIComponent(req.url.split("?")[0]);
    if (process.env.FM_DEBUG) console.error("http: " + req.url);
    let file = null;
    if (u === "/" || u === "/index.html") { res.writeHead(200, { "Content-Type": "text/html" }); res.end(PAGE); return; }
    if (u.startsWith("/fm/")) file = path.join(fmDir, path.basename(u));
    else if (u.startsWith("/img/")) file = path.join(imgDir, path.basename(u));
    if (!file || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { "Content-Type": types[path.extname(file)] || "application/octet-stream" });
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((ok) => srv.listen(0, "127.0.0.1", () => ok(srv)));
}

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
function meanErr(A, B, idx, iod) {
  let s = 0;
  for (const i of idx) s += dist(A[i], B[i]);
  return (100 * s) / (idx.length * iod);
}
function blend68(P, bl) {
  return bl.map(([a, b, t]) => [(1 - t) * P[a][0] + t * P[b][0], (1 - t) * P[a][1] + t * P[b][1]]);
}
function yawBin(y) {
  const edges = [-90, -45, -15, 15, 45, 90];
  for (let k = 0; k + 1 < edges.length; k++) if (y < edges[k + 1]) return `[${edges[k]},${edges[k + 1]})`;
  return `[45,90)`;
}
const mean = (a) => (a.length ? a.reduce((x, y) => x + y, 0) / a.length : NaN);
const median = (a) => { if (!a.length) return NaN; const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; };

(async () => {
  const srv = await serve();
  const base = "http://127.0.0.1:" + srv.address().port;
  const browser = await pw.chromium.launch({ executablePath: chromiumPath,
    args: ["--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"] });
  const page = await browser.newPage();
  const logs = [];
  page.on("console", (m) => logs.push(m.text()));
  page.on("pageerror", (e) => logs.push(String(e)));
  if (process.env.FM_DEBUG) page.on("console", (m) => console.error("page: " + m.text()));
  await page.route("**/*", (r) => (r.request().url().startsWith(base) ? r.continue() : r.abort()));
  await page.goto(base + "/");
  const groups = await page.evaluate(() => window.groups());
  groups.nose = [...new Set(NOSE_EDGES.flat())].sort((a, b) => a - b);
  const labels = JSON.parse(fs.readFileSync(path.join(dataDir, "labels.json"), "utf8"));
  const bl68 = labels.ibug68_blend;
  const iris = Array.from({ length: 10 }, (_, i) => 468 + i);
  const all = Array.from({ length: 478 }, (_, i) => i);
  const cacheFile = path.join(out, "detections.json");
  const cache = fs.existsSync(cacheFile) ? JSON.parse(fs.readFileSync(cacheFile, "utf8")) : {};
  const annFiles = fs.readdirSync(annDir).filter((f) => f.endsWith(".json")).sort();
  const rows = [];
  let cpu0 = process.cpuUsage(), t0 = Date.now();
  for (const af of annFiles) {
    const ann = JSON.parse(fs.readFileSync(path.join(annDir, af), "utf8"));
    const id = af.replace(/\.json$/, "");
    const imgName = fs.readdirSync(imgDir).find((f) => f.startsWith(id + "."));
    if (!imgName || !ann.landmarks_2d) continue;
    const st = fs.statSync(path.join(imgDir, imgName));
    const key = `${imgName}:${st.size}:${st.mtimeMs}`;
    let det = cache[key];
    if (!det) {
      det = await Promise.race([page.evaluate(([u, b, r]) => window.detect(u, b, r), ["/img/" + imgName, 1.5, !process.env.FM_NORESET]),
        new Promise((_, bad) => setTimeout(() => bad(new Error(imgName + ": FaceMesh gave no result in 120 s; page log:\n" + logs.join("\n"))), 120000))]);
      if (process.env.FM_DEBUG) console.error(imgName + ": " + det.faces.length + " face(s)");
      cache[key] = det;
    }
    const ours = ann.landmarks_2d;
    const iod = dist(ours[33], ours[263]);
    let best = null, bestE = Infinity;
    for (const f of det.faces) { const e = meanErr(ours, f, all, iod); if (e < bestE) { bestE = e; best = f; } }
    // a face whose mean error exceeds one inter-ocular distance is another face (or a miss)
    const found = best && bestE < 100;
    const fitz = ann.params && ann.params.appearance && ann.params.appearance.fitzpatrick !== undefined
      ? ann.params.appearance.fitzpatrick : (ann.params && ann.params["appearance.fitzpatrick"]);
    const row = { id, image: imgName, yaw: ann.head_pose.yaw_deg, fitz: String(fitz), found, iod };
    if (found) {
      row.all = bestE;
      row.ibug68 = meanErr(blend68(ours, bl68), blend68(best, bl68), Array.from({ length: 68 }, (_, i) => i), iod);
      row.iris = meanErr(ours, best, iris, iod);
      for (const g of Object.keys(groups)) row[g] = meanErr(ours, best, groups[g], iod);
      row.fm = best;
    }
    row.ours = ours;
    rows.push(row);
  }
  fs.writeFileSync(cacheFile, JSON.stringify(cache));
  const cpu = process.cpuUsage(cpu0);
  const cols = ["all", "ibug68", "iris", "oval", "eyes", "brows", "lips", "nose"];
  const lines = [];
  const header = "| subset | n | detected | " + cols.map((c) => c === "ibug68" ? "68" : c).join(" | ") + " |";
  lines.push(header, "|" + " --- |".repeat(cols.length + 3));
  const line = (name, rs) => {
    const ok = rs.filter((r) => r.found);
    lines.push(`| ${name} | ${rs.length} | ${rs.length ? ((100 * ok.length) / rs.length).toFixed(0) : "-"} % | ` +
      cols.map((c) => (ok.length ? mean(ok.map((r) => r[c])).toFixed(2) : "-")).join(" | ") + " |");
  };
  line("all", rows);
  const bins = [...new Set(rows.map((r) => yawBin(r.yaw)))].sort((a, b) => parseFloat(a.slice(1)) - parseFloat(b.slice(1)));
  for (const b of bins) line("yaw " + b, rows.filter((r) => yawBin(r.yaw) === b));
  const fz = [...new Set(rows.map((r) => r.fitz))].sort();
  for (const f of fz) line("Fitzpatrick " + f, rows.filter((r) => r.fitz === f));
  const ok = rows.filter((r) => r.found);
  lines.push("", `NME in % of our 33-263 distance (mean over detected samples; median all: ${median(ok.map((r) => r.all)).toFixed(2)} %).`);
  lines.push(`FaceMesh: ${rows.length} images, ${((cpu.user + cpu.system) / 1e6).toFixed(1)} s CPU in node (the page's CPU is Chromium's), ${((Date.now() - t0) / 1000).toFixed(0)} s wall.`);
  // worst samples, with overlays
  const worst = ok.sort((a, b) => b.all - a.all).slice(0, worstK);
  const missed = rows.filter((r) => !r.found).slice(0, worstK);
  lines.push("", "worst samples: " + worst.map((r) => `${r.id} (${r.all.toFixed(2)} %, yaw ${r.yaw.toFixed(0)})`).join(", "));
  if (missed.length) lines.push("not detected: " + missed.map((r) => `${r.id} (yaw ${r.yaw.toFixed(0)})`).join(", "));
  for (const r of worst.concat(missed)) {
    const url = await page.evaluate(([u, o, t]) => window.overlay(u, o, t, 3), ["/img/" + r.image, r.ours, r.fm || null]);
    fs.writeFileSync(path.join(out, `worst_${r.id}.png`), Buffer.from(url.split(",")[1], "base64"));
  }
  lines.push(`overlays (ours green, FaceMesh red): ${out}/worst_*.png`);
  const text = lines.join("\n");
  console.log(text);
  fs.writeFileSync(path.join(out, "table.md"), text + "\n");
  // per sample: the figures and FaceMesh's 478 points (what tools/landmark-triangulate.py fits to)
  if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(rows.map((r) => { const { fm, ours: o, ...rest } = r;
    return { ...rest, fm: fm ? fm.map((p) => [+p[0].toFixed(3), +p[1].toFixed(3)]) : null }; })));
  await browser.close();
  srv.close();
  if (!ok.length) { console.error("bench/facemesh: FaceMesh found no face; page log:\n" + logs.join("\n")); process.exit(1); }
})().catch((e) => { console.error("bench/facemesh: " + (e && e.stack || e)); process.exit(1); });
