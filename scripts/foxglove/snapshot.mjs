// Open recordings with layouts in Foxglove Studio 1.48 (headless Chromium), take
// screenshots and check what the viewer reports. Used by scripts/foxglove_snapshots.sh.
//
//   node snapshot.mjs ROOT OUT SHOT...
//   SHOT = NAME=RECORDING,LAYOUT[,seek=SECONDS][,play=SECONDS]
//
// ROOT is the web root (index.html, host.js, vendor/, assets/, layouts/LAYOUT.json and
// the recordings); it is served on 127.0.0.1 with HTTP Range support, which Foxglove's
// remote-file source needs. Per shot, OUT gets NAME.png (the window once the data has
// loaded, paused at the start or at the seek time), NAME-panelN.png (each panel),
// NAME-played.png (after playing, with play=), NAME-problems.png (the Problems tab) and
// NAME.log (console, page errors, failed requests). A shot fails when the Problems tab
// does not say "No problems found", on a page error, or when a request for one of ROOT's
// files fails; the exit status is then 1.
import fs from "node:fs";
import http from "node:http";
import path from "node:path";
import puppeteer from "puppeteer-core";

const [root, out, ...specs] = process.argv.slice(2);
if (!root || !out || specs.length === 0) {
  console.error("usage: node snapshot.mjs ROOT OUT NAME=RECORDING,LAYOUT[,seek=S][,play=S]...");
  process.exit(2);
}
const SETTLE_MS = Number(process.env.SETTLE_S ?? 12) * 1000;
const LOAD_TIMEOUT_MS = 180_000;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function parseShot(spec) {
  const m = spec.match(/^([\w.-]+)=([^,]+),([^,]+)((?:,(?:seek|play)=[\d.]+)*)$/);
  if (!m) throw new Error(`bad shot ${JSON.stringify(spec)}: want NAME=RECORDING,LAYOUT[,seek=S][,play=S]`);
  const opts = Object.fromEntries(
    m[4].split(",").filter(Boolean).map((kv) => kv.split("=")).map(([k, v]) => [k, Number(v)]),
  );
  for (const f of [m[2], `layouts/${m[3]}.json`]) {
    if (!fs.existsSync(path.join(root, f))) throw new Error(`shot ${m[1]}: no ${f} under ${root}`);
  }
  return { name: m[1], recording: m[2], layout: m[3], seek: opts.seek, play: opts.play };
}

// --- static server with Range support ------------------------------------------------
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".json": "application/json",
  ".wasm": "application/wasm", ".css": "text/css", ".png": "image/png", ".svg": "image/svg+xml",
  ".woff2": "font/woff2", ".ttf": "font/ttf" };
function serve(dir) {
  const base = fs.realpathSync(dir);
  const server = http.createServer((req, res) => {
    const rel = decodeURIComponent(new URL(req.url, "http://x").pathname);
    const file = path.join(base, rel.endsWith("/") ? rel + "index.html" : rel);
    let stat;
    try {
      stat = fs.statSync(file);
    } catch {
      stat = undefined;
    }
    if (!file.startsWith(base) || !stat?.isFile()) {
      res.writeHead(404).end();
      return;
    }
    const headers = { "Content-Type": TYPES[path.extname(file)] ?? "application/octet-stream",
      "Accept-Ranges": "bytes", "Cache-Control": "no-store" };
    const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
    let start = 0;
    let end = stat.size - 1;
    let status = 200;
    if (range) {
      if (range[1] === "") {
        start = Math.max(0, stat.size - Number(range[2]));
      } else {
        start = Number(range[1]);
        if (range[2] !== "") end = Math.min(end, Number(range[2]));
      }
      if (start > end) {
        res.writeHead(416, { "Content-Range": `bytes */${stat.size}` }).end();
        return;
      }
      status = 206;
      headers["Content-Range"] = `bytes ${start}-${end}/${stat.size}`;
    }
    headers["Content-Length"] = String(end - start + 1);
    res.writeHead(status, headers);
    if (req.method === "HEAD") {
      res.end();
      return;
    }
    fs.createReadStream(file, { start, end }).pipe(res);
  });
  return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

// --- one shot ------------------------------------------------------------------------
function rfc3339(seconds) {
  const ns = BigInt(Math.round(seconds * 1e9));
  const s = ns / 1_000_000_000n;
  const frac = (ns % 1_000_000_000n).toString().padStart(9, "0");
  return new Date(Number(s) * 1000).toISOString().replace(/\.\d{3}Z$/, `.${frac}Z`);
}

async function clickTab(page, label) {
  return page.evaluate((re) => {
    const tab = [...document.querySelectorAll('[role="tab"]')]
      .find((t) => new RegExp(re, "i").test(t.innerText.trim()));
    if (tab) tab.click();
    return Boolean(tab);
  }, label);
}

async function shoot(browser, origin, shot) {
  const lines = [];
  const note = (s) => lines.push(s);
  const failures = [];
  const ctx = await browser.createBrowserContext();
  const page = await ctx.newPage();
  page.on("console", (m) => note(`[console.${m.type()}] ${m.text().slice(0, 1000)}`));
  page.on("pageerror", (e) => {
    note(`[pageerror] ${String(e).slice(0, 1000)}`);
    failures.push(`page error: ${String(e).split("\n")[0].slice(0, 200)}`);
  });
  const own = (u) => u.startsWith(origin) && !u.endsWith("/favicon.ico");
  page.on("requestfailed", (r) => {
    note(`[requestfailed] ${r.url()} ${r.failure()?.errorText}`);
    // the player cancels range reads it no longer needs
    if (own(r.url()) && r.failure()?.errorText !== "net::ERR_ABORTED") {
      failures.push(`request failed: ${r.url()}`);
    }
  });
  page.on("response", (r) => {
    if (r.status() >= 400) {
      note(`[http ${r.status()}] ${r.url()}`);
      if (own(r.url())) failures.push(`HTTP ${r.status()}: ${r.url()}`);
    }
  });
  const q = new URLSearchParams({ layout: shot.layout, layoutId: shot.layout, ds: "remote-file",
    "ds.url": `${origin}/${shot.recording}` });
  if (shot.seek !== undefined) q.set("time", rfc3339(shot.seek));
  const url = `${origin}/index.html?${q}`;
  note(`[snapshot] open ${url}`);
  const t0 = Date.now();
  let problems = "(Problems tab not found)";
  try {
    await page.goto(url, { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    // Loaded: the data source sidebar lists the recording's topics.
    await page.waitForFunction(() => {
      const t = document.body.innerText;
      return /\/tf|\/trace/.test(t) && !/Loading|Initializing/i.test(t);
    }, { timeout: LOAD_TIMEOUT_MS, polling: 1000 });
    note(`[snapshot] loaded after ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    await sleep(SETTLE_MS); // plots preload their blocks, the 3D panel draws
    // close first-run hints that cover the panels
    await page.evaluate(() => document.querySelectorAll('[data-testid="CloseIcon"]')
      .forEach((el) => el.closest("button")?.click()));
    await sleep(500);
    await page.screenshot({ path: path.join(out, `${shot.name}.png`) });
    if (await clickTab(page, "^problems")) {
      await sleep(1000);
      // the tab's content follows the tab strip (after a divider)
      problems = await page.evaluate(() => {
        const strip = [...document.querySelectorAll('[role="tab"]')]
          .find((t) => /^problems/i.test(t.innerText.trim()))?.closest(".MuiTabs-root");
        let text = "";
        for (let n = strip?.nextElementSibling; n; n = n.nextElementSibling) text += n.innerText;
        return text.trim();
      });
      await page.screenshot({ path: path.join(out, `${shot.name}-problems.png`),
        clip: { x: 0, y: 0, width: 480, height: 1000 } });
      await clickTab(page, "^topics");
    }
    if (!/^No problems found$/.test(problems)) {
      failures.push(`Problems tab: ${JSON.stringify(problems.slice(0, 500))}`);
    }
    if (shot.play) {
      const pressed = await page.evaluate(() => {
        const b = [...document.querySelectorAll("button")].find((x) =>
          /^play$/i.test(x.getAttribute("title") ?? x.getAttribute("aria-label") ?? ""));
        b?.click();
        return Boolean(b);
      });
      if (!pressed) await page.keyboard.press("Space");
      await sleep(shot.play * 1000);
      await page.screenshot({ path: path.join(out, `${shot.name}-played.png`) });
    }
    const panels = await page.$$(".mosaic-window");
    for (const [i, p] of panels.entries()) {
      await p.screenshot({ path: path.join(out, `${shot.name}-panel${i}.png`) });
    }
    note(`[snapshot] ${panels.length} panels`);
  } catch (e) {
    failures.push(`driver: ${String(e).split("\n")[0]}`);
  } finally {
    note(`[snapshot] Problems tab: ${JSON.stringify(problems)}`);
    fs.writeFileSync(path.join(out, `${shot.name}.log`), lines.join("\n") + "\n");
    await ctx.close();
  }
  const errors = lines.filter((l) => l.startsWith("[console.error]")).length;
  return { failures, problems, errors, seconds: (Date.now() - t0) / 1000 };
}

// --- main ----------------------------------------------------------------------------
let shots;
try {
  shots = specs.map(parseShot);
} catch (e) {
  console.error(String(e.message));
  process.exit(2);
}
fs.mkdirSync(out, { recursive: true });
const server = await serve(root);
const origin = `http://127.0.0.1:${server.address().port}`;
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist", "--no-first-run", "--window-size=1600,1000"],
  defaultViewport: { width: 1600, height: 1000 },
  protocolTimeout: 300_000,
});
let failed = 0;
try {
  for (const shot of shots) {
    const r = await shoot(browser, origin, shot);
    const where = `${shot.recording} with ${shot.layout}` +
      (shot.seek !== undefined ? ` at ${shot.seek} s` : "");
    const status = r.failures.length ? "FAIL" : "ok";
    console.log(`${status.padEnd(4)} ${shot.name}: ${where}; Problems tab: ${JSON.stringify(r.problems)}; ` +
      `page errors: ${r.failures.filter((f) => f.startsWith("page error")).length}; ` +
      `console errors: ${r.errors}; ${r.seconds.toFixed(0)} s`);
    for (const f of r.failures) console.log(`     ${f}`);
    if (r.failures.length) failed++;
  }
} finally {
  await browser.close();
  server.close();
}
console.log(`${shots.length - failed} of ${shots.length} shots passed; screenshots and logs in ${out}`);
process.exit(failed ? 1 : 0);
