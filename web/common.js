// Shared by the run report (report.js) and the compare index (index.js): the data bundle that
// csqmi::report embeds (modules/report/src/bundle.hpp describes its layout), CSV tables, charts.
// Prepended to each page's script, so it declares plain functions (no imports or exports).

/** Decodes the page's base64 data element and inflates it (zlib deflate) into a bundle. */
async function loadBundle(elementId = 'csqmi-data') {
  const b64 = document.getElementById(elementId).textContent.trim();
  const raw = atob(b64);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
  return parseBundle(await new Response(stream).arrayBuffer());
}

/** Sections of a bundle: name -> {offset, length}, with typed views and text decoding. */
function parseBundle(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'CSQB') throw new Error('report data: bad magic ' + magic);
  const version = dv.getUint32(4, true);
  if (version !== 1) throw new Error('report data: version ' + version);
  const count = dv.getUint32(8, true);
  const align = (p) => (p + 7) & ~7;
  const dec = new TextDecoder();
  const sections = new Map();
  let p = 16;
  for (let i = 0; i < count; ++i) {
    const nameLen = dv.getUint32(p, true);
    p += 4;
    const name = dec.decode(new Uint8Array(buf, p, nameLen));
    p = align(p + nameLen);
    const len = Number(dv.getBigUint64(p, true));
    p += 8;
    sections.set(name, { offset: p, length: len });
    p = align(p + len);
  }
  const get = (name) => sections.get(name);
  return {
    has: (name) => sections.has(name),
    names: () => [...sections.keys()],
    text: (name) => {
      const s = get(name);
      return s ? dec.decode(new Uint8Array(buf, s.offset, s.length)) : null;
    },
    json: (name) => {
      const s = get(name);
      return s ? JSON.parse(dec.decode(new Uint8Array(buf, s.offset, s.length))) : null;
    },
    u8: (name) => { const s = get(name); return s ? new Uint8Array(buf, s.offset, s.length) : new Uint8Array(0); },
    u32: (name) => { const s = get(name); return s ? new Uint32Array(buf, s.offset, s.length / 4) : new Uint32Array(0); },
    f32: (name) => { const s = get(name); return s ? new Float32Array(buf, s.offset, s.length / 4) : new Float32Array(0); },
    f64: (name) => { const s = get(name); return s ? new Float64Array(buf, s.offset, s.length / 8) : new Float64Array(0); },
  };
}

/** RFC 4180 CSV: a header and rows of strings; col(name) gives a column as numbers (NaN if empty). */
function parseCsv(text) {
  if (!text) return null;
  const rows = [];
  let row = [], field = '', quoted = false;
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (quoted) {
      if (c === '"') {
        if (text[i + 1] === '"') { field += '"'; ++i; } else quoted = false;
      } else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(field); field = ''; }
    else if (c === '\n' || c === '\r') {
      if (c === '\r' && text[i + 1] === '\n') ++i;
      row.push(field); field = '';
      rows.push(row); row = [];
    } else field += c;
  }
  if (field !== '' || row.length > 0) { row.push(field); rows.push(row); }
  const header = rows.shift() || [];
  return csvTable(header, rows);
}

/** A table from its rows of strings (header first), with the accessors of parseCsv. */
function csvTable(header, rows) {
  const index = new Map(header.map((h, i) => [h, i]));
  const num = (s) => (s === undefined || s === '' ? NaN : Number(s));
  return {
    header,
    rows,
    has: (name) => index.has(name),
    index: (name) => (index.has(name) ? index.get(name) : -1),
    col: (name) => {
      const k = index.get(name);
      return Float64Array.from(rows, (r) => (k === undefined ? NaN : num(r[k])));
    },
    get: (r, name) => { const k = index.get(name); return k === undefined ? undefined : r[k]; },
    num: (r, name) => { const k = index.get(name); return k === undefined ? NaN : num(r[k]); },
  };
}

/**
 * A CSV file of the bundle: embedded as it is ("<name>") or as columns ("<name>.cols": the row
 * count, the header and each column separated by 0x1E, fields by 0x1F). Null when absent.
 */
function csvSection(S, name) {
  if (S.has(name)) return parseCsv(S.text(name));
  if (!S.has(name + '.cols')) return null;
  const parts = S.text(name + '.cols').split('\x1e');
  const n = Number(parts[0]);
  const header = parts[1].split('\x1f');
  const cols = parts.slice(2).map((c) => (n > 0 ? c.split('\x1f') : []));
  const rows = new Array(n);
  for (let r = 0; r < n; ++r) rows[r] = cols.map((c) => c[r]);
  return csvTable(header, rows);
}

/** Index of the last element <= x in an ascending array (-1 when none). */
function lastAtOrBefore(arr, x) {
  let lo = 0, hi = arr.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (arr[mid] <= x) lo = mid + 1; else hi = mid;
  }
  return lo - 1;
}

/** Viridis, sampled (matplotlib's), for f in [0, 1]: [r, g, b] in [0, 1]. */
const VIRIDIS = [[68, 1, 84], [72, 35, 116], [64, 67, 135], [52, 94, 141], [41, 120, 142],
  [32, 144, 140], [34, 167, 132], [68, 190, 112], [121, 209, 81], [189, 222, 38], [253, 231, 37]];
function viridis(f) {
  if (!(f >= 0)) f = 0;
  if (f > 1) f = 1;
  const x = f * (VIRIDIS.length - 1), i = Math.min(Math.floor(x), VIRIDIS.length - 2), u = x - i;
  return VIRIDIS[i].map((a, k) => (a + u * (VIRIDIS[i + 1][k] - a)) / 255);
}
function cssColor(rgb) {
  return `rgb(${rgb.map((v) => Math.round(v * 255)).join(',')})`;
}

/** Formats a number for people: a few significant digits, '-' for NaN. */
function fmt(v, digits = 4) {
  if (typeof v === 'string') v = v === '' ? NaN : Number(v);
  if (!Number.isFinite(v)) return '-';
  if (Number.isInteger(v) && Math.abs(v) < 1e9) return String(v);
  return Number(v.toPrecision(digits)).toString();
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}

/**
 * A line chart on a canvas: series [{x: Float64Array, y: Float64Array, color, label}], an
 * optional vertical cursor at cursorX. Returns the x range mapping (for clicks).
 */
function drawChart(canvas, series, opts = {}) {
  const ctx = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height;
  const L = 58, R = 8, T = 16, B = 20;
  ctx.clearRect(0, 0, W, H);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, W, H);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const s of series) {
    for (let i = 0; i < s.x.length; ++i) {
      if (!Number.isFinite(s.x[i]) || !Number.isFinite(s.y[i])) continue;
      x0 = Math.min(x0, s.x[i]); x1 = Math.max(x1, s.x[i]);
      y0 = Math.min(y0, s.y[i]); y1 = Math.max(y1, s.y[i]);
    }
  }
  if (opts.xMax !== undefined) x1 = Math.max(x1, opts.xMax);
  if (!(x1 > x0)) { x0 = 0; x1 = Math.max(1, x1); }
  if (opts.yMin !== undefined) y0 = Math.min(y0, opts.yMin);
  if (!(y1 > y0)) { y1 = y0 + 1; }
  const px = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R);
  const py = (y) => H - B - ((y - y0) / (y1 - y0)) * (H - T - B);
  ctx.strokeStyle = '#999';
  ctx.lineWidth = 1;
  ctx.strokeRect(L, T, W - L - R, H - T - B);
  ctx.fillStyle = '#444';
  ctx.font = '10px system-ui, sans-serif';
  ctx.textAlign = 'right';
  ctx.fillText(fmt(y1, 3), L - 3, T + 8);
  ctx.fillText(fmt(y0, 3), L - 3, H - B);
  ctx.textAlign = 'left';
  ctx.fillText(fmt(x0, 3) + ' s', L, H - 6);
  ctx.textAlign = 'right';
  ctx.fillText(fmt(x1, 4) + ' s', W - R, H - 6);
  ctx.textAlign = 'left';
  ctx.fillText(opts.title || '', L + 4, T - 4);
  for (const s of series) {
    ctx.strokeStyle = s.color || '#1565c0';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    let started = false;
    for (let i = 0; i < s.x.length; ++i) {
      if (!Number.isFinite(s.x[i]) || !Number.isFinite(s.y[i])) continue;
      if (!started) { ctx.moveTo(px(s.x[i]), py(s.y[i])); started = true; } else ctx.lineTo(px(s.x[i]), py(s.y[i]));
    }
    ctx.stroke();
  }
  if (opts.legend) {
    let lx = L + 8;
    ctx.textAlign = 'left';
    for (const s of series) {
      if (!s.label) continue;
      ctx.fillStyle = s.color;
      ctx.fillRect(lx, T + 6, 10, 3);
      ctx.fillStyle = '#333';
      ctx.fillText(s.label, lx + 13, T + 11);
      lx += 18 + ctx.measureText(s.label).width;
    }
  }
  if (opts.cursorX !== undefined && Number.isFinite(opts.cursorX)) {
    ctx.strokeStyle = '#d32f2f';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(px(opts.cursorX), T);
    ctx.lineTo(px(opts.cursorX), H - B);
    ctx.stroke();
  }
  return { x0, x1, left: L, right: W - R };
}
