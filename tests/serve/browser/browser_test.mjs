// floc serve's page end to end in headless Chromium (Debian's, driven by playwright-core):
// frames arrive and change, a drag rotates the view, the noise slider makes E fall on the
// page, and a recording of two seconds is an MP4 that ffprobe reads. Prints the frames per
// second the page shows at 1280x720 and the latency from POST /api/set to a frame showing it.
//   node browser_test.mjs FLOC_EXE SOURCE_DIR SCRATCH_DIR
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

// playwright-core comes from tests/serve/browser/package-lock.json (scripts/test installs it):
// without it the test is skipped, saying how to install it.
let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch {
  console.log("SKIPPED: playwright-core is not installed (cd tests/serve/browser && npm ci)");
  process.exit(0);
}

const [floc, source, scratch] = process.argv.slice(2);
fs.rmSync(scratch, { recursive: true, force: true });
fs.mkdirSync(scratch, { recursive: true });
const fail = (what) => { console.error("FAIL: " + what); process.exitCode = 1; throw new Error(what); };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, test, seconds) {
  const end = Date.now() + seconds * 1000;
  for (;;) {
    const v = await test();
    if (v) return v;
    if (Date.now() > end) fail(what + " (waited " + seconds + " s)");
    await sleep(100);
  }
}

// An ordered flock (E near 1) that noise can break.
const scene = path.join(scratch, "browser.toml");
fs.writeFileSync(scene, '[start]\nstate = "ordered"\nequilibration = 5.0\n' +
                        "[render]\nwidth = 1280\nheight = 720\n");
const urlFile = path.join(scratch, "url.txt");
const server = spawn(floc, ["serve", scene, "--port", "0", "--url-file", urlFile, "-o", path.join(scratch, "out")],
                     { stdio: ["ignore", "inherit", "inherit"] });
let browser;
try {
  await until("floc serve printed its URL", () => fs.existsSync(urlFile), 60);
  const url = fs.readFileSync(urlFile, "utf8").trim();
  const token = new URL(url).searchParams.get("token");
  const api = async (p, init = {}) => {
    const r = await fetch(new URL(p, url) + (p.includes("?") ? "&" : "?") + "token=" + token, init);
    return r;
  };
  browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ["--no-sandbox"] });
  const page = await browser.newPage({ viewport: { width: 1700, height: 1000 } });
  page.on("pageerror", (e) => fail("page error: " + e.message));
  await page.goto(url);
  const frameNo = () => page.$eval("#frame", (c) => Number(c.dataset.frame || 0));
  const first = await until("a first frame on the page", async () => (await frameNo()) || 0, 30);
  await until("frames change", async () => (await frameNo()) > first + 5, 30);
  // Frames drawn on the page over 5 s.
  const drawn = () => page.$eval("#frame", (c) => Number(c.dataset.drawn || 0));
  const d0 = await drawn(), t0 = Date.now();
  await sleep(5000);
  const fps = ((await drawn()) - d0) / ((Date.now() - t0) / 1000);
  console.log(`[ page    ] ${fps.toFixed(1)} frames/s shown at 1280x720`);
  if (!(fps > 0)) fail("the page draws no frames");  // the rate is reported, not asserted

  // Drag: the camera turns, and the frame with it.
  const az0 = (await (await api("/api/state")).json()).keys["camera.azimuth"];
  const shot0 = await page.locator("#frame").screenshot();
  const box = await page.locator("#frame").boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  for (let k = 1; k <= 10; ++k) await page.mouse.move(box.x + box.width / 2 + 25 * k, box.y + box.height / 2, { steps: 2 });
  await page.mouse.up();
  await until("the drag turns the camera", async () => {
    const az = (await (await api("/api/state")).json()).keys["camera.azimuth"];
    return Math.abs(az - az0) > 45;
  }, 30);
  await sleep(300);
  const shot1 = await page.locator("#frame").screenshot();
  if (shot0.equals(shot1)) fail("the view did not change after the drag");

  // A checkbox: the E(t) plot off and on again.
  const plotBox = page.locator('.toggles input[data-key="overlay.plot"]');
  await until("the page shows the plot's key", async () => plotBox.isChecked(), 20);
  await plotBox.click();
  await until("the plot turned off", async () =>
    (await (await api("/api/state")).json()).keys["overlay.plot"] === false, 20);
  await plotBox.click();
  await until("the plot turned on", async () =>
    (await (await api("/api/state")).json()).keys["overlay.plot"] === true, 20);

  // The selects and the highlight field reach the server: colormap, theme, frame, and two
  // agents picked out (then none again).
  const keyOf = async (key) => (await (await api("/api/state")).json()).keys[key];
  for (const [id, key, value] of [["colormap", "render.colormap", "magma"],
                                  ["theme", "render.theme", "print"],
                                  ["view-frame", "camera.frame", "flock"]]) {
    await page.selectOption("#" + id, value);
    await until(`${key} = ${value} from the page`, async () => (await keyOf(key)) === value, 20);
  }
  await page.fill("#highlight", "3, 17");
  await page.locator("#highlight").press("Enter");
  await until("render.highlight = [3, 17] from the page", async () =>
    JSON.stringify(await keyOf("render.highlight")) === "[3,17]", 20);
  await page.locator('input[data-key="render.others_alpha"]').fill("0.3");
  await until("render.others_alpha = 0.3 from the page", async () =>
    Math.abs((await keyOf("render.others_alpha")) - 0.3) < 1e-9, 20);
  await page.fill("#highlight", "3, x");
  await page.locator("#highlight").press("Enter");
  await until("a bad highlight is said on the page", async () =>
    (await page.textContent("#error")).includes("random:K"), 20);
  await page.fill("#highlight", "");
  await page.locator("#highlight").press("Enter");
  await until("render.highlight = [] from the page", async () =>
    JSON.stringify(await keyOf("render.highlight")) === "[]", 20);
  for (const [id, key, value] of [["theme", "render.theme", "dark"], ["view-frame", "camera.frame", "lab"]]) {
    await page.selectOption("#" + id, value);
    await until(`${key} = ${value} from the page`, async () => (await keyOf(key)) === value, 20);
  }

  // Latency: a change posted through the API (by the page, which holds control now), seen
  // in a frame on the page.
  // Measured in the page: from the request to the first frame drawn with its seq (5 times,
  // the median).
  const latencies = [];
  for (let k = 0; k < 5; ++k) {
    latencies.push(await page.evaluate(async (distance) => {
      const t0 = performance.now();
      const { seq } = await api("POST", "/api/set", { "camera.distance": distance });
      const frame = document.getElementById("frame");
      while (Number(frame.dataset.seq || 0) < seq) await new Promise((r) => requestAnimationFrame(r));
      return performance.now() - t0;
    }, 3 + 0.1 * k));
    await sleep(200);
  }
  latencies.sort((a, b) => a - b);
  console.log(`[ latency ] POST /api/set to the first frame on the page that shows it: ` +
              `median ${latencies[2].toFixed(0)} ms (${latencies.map((l) => l.toFixed(0)).join(", ")})`);
  // Another client is refused while the page controls.
  const other = await api("/api/pause", { method: "POST", headers: { "X-Floc-Client": "script" } });
  if (other.status !== 409) fail("a second client could steer: " + other.status);

  // The noise slider: E falls on the page.
  const e0 = Number(await page.$eval("#readout", (r) => r.dataset.e));
  if (!(e0 > 0.9)) fail("the ordered start shows E = " + e0);
  await page.locator('input[data-key="model.noise"]').fill("2000");
  await until("E falls after the noise slider moved", async () =>
    Number(await page.$eval("#readout", (r) => r.dataset.e)) < 0.6, 60);
  await page.screenshot({ path: path.join(scratch, "page.jpg"), type: "jpeg", quality: 85,
                         clip: { x: 0, y: 0, width: 1700, height: 830 } });
  console.log(`[ noise   ] E fell from ${e0.toFixed(3)} below 0.6 with the noise slider at 2000`);

  // Record two seconds; the movie is listed and ffprobe reads it.
  await page.click("#record");
  await until("recording", async () => (await page.textContent("#record")) === "stop recording", 20);
  await sleep(2000);
  await page.click("#record");
  const href = await until("the recording listed", async () => page.$eval("#recordings", (d) => {
    const a = d.querySelector("a");
    return a ? a.getAttribute("href") : null;
  }), 20);
  const movie = Buffer.from(await (await fetch(new URL(href, url))).arrayBuffer());
  const file = path.join(scratch, "recorded.mp4");
  fs.writeFileSync(file, movie);
  const frames = Number(execFileSync("ffprobe", ["-v", "error", "-count_frames", "-select_streams", "v:0",
    "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", file]).toString().trim());
  console.log(`[ record  ] ${frames} frames in the two-second recording`);
  if (!(frames >= 2)) fail("the recording has " + frames + " frames");
  console.log("PASS");
} finally {
  if (browser) await browser.close();
  server.kill("SIGINT");
}
