// Drives the HMI page in Debian's headless Chromium (playwright-core) and prints a JSON report
// that tests/test_hmi_browser.py checks against the generated fk.
// Usage: node tests/hmi_browser.mjs URL OUT_DIR
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, outDir] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), "dhgen-hmi-chromium-"));
const report = { console_errors: [], steps: {}, times: {} };
const T0 = Date.now();
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1500, height: 1000 },
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader"],
});
try {
  const page = context.pages()[0] || (await context.newPage());
  page.on("console", (m) => { if (m.type() === "error") report.console_errors.push(m.text()); });
  page.on("pageerror", (e) => report.console_errors.push(String(e)));
  page.setDefaultTimeout(20000);

  const settled = () => page.waitForFunction(() => {
    const h = window.hmi;
    return h && h.state && !h.busy && h.q.every((v, j) => v === h.state.q[j]);
  });
  const readout = () => page.evaluate(() => {
    const text = (id) => document.getElementById(id).textContent;
    const n = window.hmi.config.nq;
    return {
      q: JSON.parse(JSON.stringify(window.hmi.q)),
      slider: Array.from({ length: n }, (_, j) => Number(document.getElementById(`joint-${j}`).value)),
      field: Array.from({ length: n }, (_, j) => Number(document.getElementById(`joint-${j}-value`).value)),
      T: [0, 1, 2, 3].map((r) => [0, 1, 2, 3].map((c) => Number(text(`T-${r}-${c}`)))),
      position_mm: ["x", "y", "z"].map((a) => Number(text(`pos-${a}`))),
      rpy_deg: ["roll", "pitch", "yaw"].map((a) => Number(text(`rpy-${a}`))),
      manipulability: Number(text("manipulability")),
      singularity_factors: [0, 1, 2].map((i) => text(`sf-${i}`)),
      cond_A: Number(text("condA")),
      gravity: Array.from({ length: n }, (_, j) => Number(text(`g-${j}`))),
      message: text("jog-message"),
      message_class: document.getElementById("jog-message").className,
    };
  });
  // n animation frames of the page: the scene has drawn its latest state (no wall-clock wait)
  const frames = (n) => page.evaluate((count) => new Promise((done) => {
    const step = (left) => (left === 0 ? done() : requestAnimationFrame(() => step(left - 1)));
    step(count);
  }), n);
  const shot = async (name) => {
    report.times[name] = (Date.now() - T0) / 1000;
    await frames(2);
    await page.screenshot({ path: join(outDir, `${name}.png`) });
    await page.locator("#scene").screenshot({ path: join(outDir, `${name}_scene.png`) });
  };

  await page.goto(url);
  await page.waitForSelector("body[data-ready='1']");
  await settled();
  report.steps.home = await readout();
  report.robot = await page.evaluate(() => window.hmi.config.robot);
  await shot("01_home");

  // joint jog: the keyboard moves the sliders of q1 (+1°) and q2 (+2°), 0.1° per key press
  await page.focus("#joint-0");
  for (let i = 0; i < 10; i++) await page.keyboard.press("ArrowRight");
  await page.focus("#joint-1");
  for (let i = 0; i < 20; i++) await page.keyboard.press("ArrowRight");
  await settled();
  report.steps.slider = await readout();
  await shot("02_slider");

  // Cartesian jog: z + 10 mm on the nearest branch
  await page.selectOption("#lin-step", "10");
  await page.click("#jog-z-plus");
  await page.waitForFunction(() => document.getElementById("jog-message").textContent !== "");
  await settled();
  report.steps.jog_z = await readout();
  await page.selectOption("#ang-step", "5");
  await page.click("#jog-yaw-plus");
  await page.waitForFunction(() => document.getElementById("jog-message").textContent.startsWith("yaw"));
  await settled();
  report.steps.jog_yaw = await readout();

  // an unreachable target: x + 100 mm until the arm refuses
  await page.selectOption("#lin-step", "100");
  let before = null;
  for (let i = 0; i < 20; i++) {
    before = await readout();
    await page.evaluate(() => { document.getElementById("jog-message").textContent = ""; });
    await page.click("#jog-x-plus");
    await page.waitForFunction(() => document.getElementById("jog-message").textContent !== "");
    await settled();
    const after = await readout();
    if (after.message_class.includes("error")) { report.steps.refused = { before, after, clicks: i + 1 }; break; }
  }
  await shot("03_unreachable");

  // a short simulation: 1 s of the cubic under PID + gravity compensation
  await page.selectOption("#reference", "cubic");
  await page.selectOption("#controller", "pid_gravity");
  await page.fill("#duration", "1");
  const inkBefore = await page.evaluate(() => Array.from(document.querySelectorAll("#plots canvas"), (_, j) => 0));
  const jogged = await page.evaluate(() => window.hmi.q.slice());  // the run must start here
  const t0 = Date.now();
  await page.click("#run");
  await page.waitForFunction(() => document.getElementById("sim-status").textContent.startsWith("done"), null, { timeout: 40000 });
  report.steps.simulation = {
    seconds: (Date.now() - t0) / 1000,
    status: await page.textContent("#sim-status"),
    last_run: await page.evaluate(() => window.hmi.lastRun),
    samples: await page.evaluate(() => window.hmi.lastRun.samples),
    ink: await page.evaluate(() => Array.from(document.querySelectorAll("#plots canvas"), (c) => {
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let blue = 0, red = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 80 && d[i + 2] > 150) blue++;
        if (d[i] > 150 && d[i + 1] < 80 && d[i + 2] < 80) red++;
      }
      return { blue, red };
    })),
    ink_before: inkBefore,
    jogged_q: jogged,
    first: await page.evaluate(() => ({ q: window.hmi.lastRunData.q[0], q_des: window.hmi.lastRunData.q_des[0] })),
    notes: await page.textContent("#sim-notes"),
  };
  report.steps.after_simulation = await readout();
  await shot("04_simulation");

  // stop: the ellipse for 5 s, stopped once it is moving
  await page.selectOption("#reference", "ellipse");
  await page.selectOption("#controller", "computed_torque");
  await page.fill("#duration", "5");
  const ellipseStart = await page.evaluate(() => window.hmi.q.slice());
  await page.click("#run");
  await page.waitForFunction(() => /running: t = (0\.[3-9]|[1-9])/.test(document.getElementById("sim-status").textContent), null, { timeout: 40000 });
  await page.click("#stop");
  await page.waitForFunction(() => document.getElementById("sim-status").textContent.startsWith("stopped"));
  report.steps.stop = {
    status: await page.textContent("#sim-status"),
    last_run: await page.evaluate(() => window.hmi.lastRun),
    start_q: ellipseStart,
    first: await page.evaluate(() => ({ q: window.hmi.lastRunData.q[0], q_des: window.hmi.lastRunData.q_des[0] })),
    notes: await page.textContent("#sim-notes"),
  };
  await frames(20); // playback advances once per frame: 20 frames after stop, nothing more shown
  report.steps.stop.shown_later = await page.evaluate(() => window.hmi.lastRun.shown);

  // the workspace cloud
  await page.click("#workspace");
  await page.waitForFunction(() => document.getElementById("workspace").textContent === "hide workspace");
  await shot("05_workspace");

  // another robot: the Stanford arm (prismatic joint 3)
  await page.selectOption("#robot", "stanford");
  await page.waitForFunction(() => window.hmi.config.robot === "stanford");
  await settled();
  await page.focus("#joint-2");
  for (let i = 0; i < 20; i++) await page.keyboard.press("ArrowRight");
  await settled();
  report.steps.stanford = await readout();
  report.steps.stanford.units = await page.evaluate(() => Array.from(document.querySelectorAll(".joint > span:not(.limits)"), (s) => s.textContent));
  await page.click("#jog-y-plus");
  await page.waitForFunction(() => document.getElementById("jog-message").textContent !== "");
  await settled();
  report.steps.stanford_jog = await readout();
  await shot("06_stanford");
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(JSON.stringify(report));
