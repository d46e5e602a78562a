// floc compare's report folder, copied away from the images it compares (as a CI artifact
// is uploaded), opens in headless Chromium (Debian's, driven by playwright-core) with every
// image it shows loaded: the expected and actual copies and the difference images.
//   node report_test.mjs FLOC_EXE SCRATCH_DIR
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { pathToFileURL } from "node:url";

let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch {
  console.log("SKIPPED: playwright-core is not installed (cd tests/serve/browser && npm ci)");
  process.exit(0);
}

const [floc, scratch] = process.argv.slice(2);
fs.rmSync(scratch, { recursive: true, force: true });
const golden = path.join(scratch, "golden"), actual = path.join(scratch, "actual");
fs.mkdirSync(golden, { recursive: true });
fs.mkdirSync(actual, { recursive: true });
const scene = path.join(path.dirname(floc), "..", "..", "scenes", "paper-n200.toml");
const snapshot = (at, out) =>
  execFileSync(floc, ["snapshot", fs.existsSync(scene) ? scene : "paper-n200", "--at", at,
                      "--size", "160x120", "-q", "-o", out]);
// Two frames that agree and one that does not (a name with a space, to be percent-encoded).
snapshot("1", path.join(golden, "same.png"));
fs.copyFileSync(path.join(golden, "same.png"), path.join(actual, "same.png"));
snapshot("1", path.join(golden, "t 2.png"));
snapshot("2", path.join(actual, "t 2.png"));
const compared = spawnSync(floc, ["compare", golden, actual]);
if (compared.status !== 1) {
  console.error("FAIL: floc compare exited " + compared.status + ": " + compared.stdout + compared.stderr);
  process.exit(1);
}
// The report alone, somewhere else; the images it compared gone.
const moved = path.join(scratch, "uploaded", "report");
fs.cpSync(path.join(actual, "compare-report"), moved, { recursive: true });
fs.rmSync(golden, { recursive: true });
fs.rmSync(actual, { recursive: true });

const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const page = await browser.newPage();
  await page.goto(pathToFileURL(path.join(moved, "report.html")).href);
  await page.waitForLoadState("load");
  const images = await page.$$eval("img", (all) =>
    all.map((i) => ({ src: i.getAttribute("src"), ok: i.complete && i.naturalWidth > 0 })));
  const broken = images.filter((i) => !i.ok).map((i) => i.src);
  console.log(`[ report  ] ${images.length} images in the moved report, ${broken.length} broken`);
  // same.png: expected and actual; t 2.png: expected, actual and its difference.
  if (images.length !== 5 || broken.length > 0) {
    console.error("FAIL: images " + JSON.stringify(images));
    process.exit(1);
  }
  console.log("PASS");
} finally {
  await browser.close();
}
