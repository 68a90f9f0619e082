// The run report's page (docs/report.md): a three.js view of the map and the run, a time slider
// that replays the map from its change log, the curves and the planning step at that time.
// csqmi::report prepends common.js and inlines three through an import map of data: URLs.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);

/** The map's cells from the bundle (see encodeCells in modules/report/src/report.cpp). */
function decodeCells(S, meta) {
  const c = meta.cells;
  const n = c.count;
  const [nx, ny] = c.dims;
  const [lx, ly, lz] = c.lo;
  const gap = S.u8('cells.gap'), kn = S.u8('cells.known'), first = S.u8('cells.first');
  const nfl = S.u8('cells.flips'), fdt = S.u8('flips.dt');
  const kx = new Int32Array(n), ky = new Int32Array(n), kz = new Int32Array(n);
  const knownAt = new Uint32Array(n);
  const flipStart = new Uint32Array(n + 1);
  const flipAt = new Uint32Array(c.flips);
  let gp = 0, kp = 0, np = 0, dp = 0, L = 0, prevKnown = 0, nf = 0;
  let v = 0;
  // Unsigned LEB128 at buf[pos]: sets v, returns the next position.
  const varint = (buf, pos) => {
    let mul = 1, b;
    v = 0;
    do {
      b = buf[pos++];
      v += (b & 0x7f) * mul;
      mul *= 128;
    } while (b & 0x80);
    return pos;
  };
  for (let i = 0; i < n; ++i) {
    gp = varint(gap, gp);
    L = i === 0 ? v : L + v;
    const x = L % nx, rest = (L - x) / nx, y = rest % ny, z = (rest - y) / ny;
    kx[i] = x + lx; ky[i] = y + ly; kz[i] = z + lz;
    kp = varint(kn, kp);
    prevKnown += v % 2 === 1 ? -(v + 1) / 2 : v / 2;
    knownAt[i] = prevKnown;
    np = varint(nfl, np);
    const count = v;
    flipStart[i] = nf;
    let t = prevKnown;
    for (let k = 0; k < count; ++k) {
      dp = varint(fdt, dp);
      t += v;
      flipAt[nf++] = t;
    }
  }
  flipStart[n] = nf;
  return { n, kx, ky, kz, knownAt, first, flipStart, flipAt, times: S.f64('times'), res: c.resolution_m };
}

/** Per cell, 1 when occupied after every recording time index < nT (the C++ rule, countsAt). */
function occupiedAt(cells, nT, out) {
  const { n, knownAt, first, flipStart, flipAt } = cells;
  for (let i = 0; i < n; ++i) {
    if (knownAt[i] >= nT) { out[i] = 0; continue; }
    let s = first[i];
    for (let f = flipStart[i], e = flipStart[i + 1]; f < e && flipAt[f] < nT; ++f) s ^= 1;
    out[i] = s;
  }
  return out;
}

function heightColor(z, z0, z1) {
  // Turbo-like ramp by height: blue (low) to red (high).
  const f = z1 > z0 ? Math.min(1, Math.max(0, (z - z0) / (z1 - z0))) : 0.5;
  const c = new THREE.Color();
  c.setHSL(0.66 * (1 - f), 0.75, 0.5);
  return c;
}

async function main() {
  const S = await loadBundle();
  const meta = S.json('meta.json');
  const summary = S.json('summary.json') || {};
  const metrics = csvSection(S, 'metrics.csv');
  const steps = csvSection(S, 'steps.csv');
  const path = csvSection(S, 'path.csv');
  const stepCands = csvSection(S, 'step_candidates.csv');
  const planCands = csvSection(S, 'candidates.csv');
  const clusters = csvSection(S, 'clusters.csv');
  const sensing = csvSection(S, 'sensing.csv');
  const isPlan = meta.kind === 'plan';
  const cells = decodeCells(S, meta);
  const res = cells.res;

  // ---- header: why the run stopped ----
  if (isPlan) {
    $('stop').textContent = `plan: ${summary.status || '?'} (${summary.reason || ''})`;
  } else {
    $('stop').textContent = `stopped: ${summary.stop_reason || '?'}` +
      (summary.stop_detail ? ` (${summary.stop_detail})` : '') +
      (summary.status === 'running' ? ' [run still in progress]' : '');
  }
  const notes = [...(meta.notes || [])];
  if (!meta.replay && !isPlan) notes.push('The map does not replay over time (final map shown).');
  $('notes').innerHTML = notes.map((n) => `<div>${escapeHtml(n)}</div>`).join('') +
    `<div>three.js ${escapeHtml(meta.three || '')}; ${cells.n} cells, ${cells.times.length} recording times.</div>`;

  // ---- scene ----
  const canvas = $('view');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.2);
  sun.position.set(0.4, -0.6, 1.0);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 5000);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, canvas);

  // Bounds: the cells' key box, else the path.
  const box = new THREE.Box3();
  const [nx, ny, nz] = meta.cells.dims;
  if (cells.n > 0) {
    const lo = meta.cells.lo;
    box.min.set(lo[0] * res, lo[1] * res, lo[2] * res);
    box.max.set((lo[0] + nx) * res, (lo[1] + ny) * res, (lo[2] + nz) * res);
  }
  if (path && path.rows.length) {
    const px = path.col('x'), py = path.col('y'), pz = path.col('z');
    for (let i = 0; i < px.length; ++i) box.expandByPoint(new THREE.Vector3(px[i], py[i], pz[i]));
  }
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const span = Math.max(size.x, size.y, 2);
  camera.position.set(center.x - 0.15 * span, center.y - 0.85 * span, center.z + 0.75 * span);
  controls.target.copy(center);
  controls.update();

  // Occupied voxels: instanced boxes for every cell that is ever occupied, coloured by height;
  // the instances of the cells occupied at the chosen time are packed to the front.
  const everOcc = [];
  {
    for (let i = 0; i < cells.n; ++i) {
      if (cells.first[i] || cells.flipStart[i + 1] > cells.flipStart[i]) everOcc.push(i);
    }
  }
  let zMin = Infinity, zMax = -Infinity;
  for (const i of everOcc) { zMin = Math.min(zMin, cells.kz[i]); zMax = Math.max(zMax, cells.kz[i]); }
  const occGeom = new THREE.BoxGeometry(res * 0.96, res * 0.96, res * 0.96);
  const occMat = new THREE.MeshLambertMaterial({ color: 0xffffff });
  const occMesh = new THREE.InstancedMesh(occGeom, occMat, Math.max(1, everOcc.length));
  occMesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  occMesh.instanceColor = new THREE.InstancedBufferAttribute(new Float32Array(3 * Math.max(1, everOcc.length)), 3);
  occMesh.instanceColor.setUsage(THREE.DynamicDrawUsage);
  occMesh.count = 0;
  occMesh.frustumCulled = false;
  scene.add(occMesh);
  // Colour by height, per ever-occupied cell (in everOcc's order).
  const occColor = new Float32Array(3 * Math.max(1, everOcc.length));
  everOcc.forEach((i, j) => {
    const c = heightColor(cells.kz[i], zMin, zMax);
    occColor[3 * j] = c.r; occColor[3 * j + 1] = c.g; occColor[3 * j + 2] = c.b;
  });
  // Free cells: points (many more of them), allocated and drawn only when asked for.
  let freePos = null;
  const freeGeom = new THREE.BufferGeometry();
  freeGeom.setDrawRange(0, 0);
  const freePts = new THREE.Points(freeGeom, new THREE.PointsMaterial({ color: 0x66bb6a, size: res * 0.5, transparent: true, opacity: 0.35, depthWrite: false }));
  freePts.frustumCulled = false;
  freePts.visible = false;
  scene.add(freePts);

  // Ground-truth outline.
  const outline = S.f32('outline');
  let outlineObj = null;
  if (outline.length) {
    const z = meta.outline ? meta.outline.z_m : 0;
    const pos = new Float32Array((outline.length / 4) * 6);
    for (let s = 0, k = 0; s < outline.length; s += 4) {
      pos[k++] = outline[s]; pos[k++] = outline[s + 1]; pos[k++] = z;
      pos[k++] = outline[s + 2]; pos[k++] = outline[s + 3]; pos[k++] = z;
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    outlineObj = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x78909c }));
    scene.add(outlineObj);
  }

  // The driven path (faint), the part driven so far (strong), the start, the robot.
  const pathGroup = new THREE.Group();
  scene.add(pathGroup);
  let pathT = new Float64Array(0), pathX = pathT, pathY = pathT, pathZ = pathT, pathYaw = pathT;
  let travelled = null;
  if (path && path.rows.length) {
    pathT = path.col('t_s'); pathX = path.col('x'); pathY = path.col('y'); pathZ = path.col('z');
    pathYaw = path.col('yaw');
    const pos = new Float32Array(3 * pathT.length);
    for (let i = 0; i < pathT.length; ++i) { pos[3 * i] = pathX[i]; pos[3 * i + 1] = pathY[i]; pos[3 * i + 2] = pathZ[i]; }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    // A plan's path is the chosen action (strong); a run's is faint, with the driven part strong.
    pathGroup.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: isPlan ? 0x0d47a1 : 0x90caf9 })));
    if (!isPlan) {
      const g2 = new THREE.BufferGeometry();
      g2.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      travelled = new THREE.Line(g2, new THREE.LineBasicMaterial({ color: 0x0d47a1 }));
      pathGroup.add(travelled);
    }
    const start = new THREE.Mesh(new THREE.SphereGeometry(0.12, 16, 12), new THREE.MeshLambertMaterial({ color: 0x2e7d32 }));
    start.position.set(pathX[0], pathY[0], pathZ[0]);
    pathGroup.add(start);
  }
  const robot = new THREE.Mesh(new THREE.ConeGeometry(0.15, 0.45, 16), new THREE.MeshLambertMaterial({ color: 0xd84315 }));
  robot.visible = !isPlan && pathT.length > 0;
  scene.add(robot);

  // Each step's chosen goal (explore) or the sensing poses (plan).
  const goals = [];
  if (stepCands) {
    for (const r of stepCands.rows) {
      if (stepCands.get(r, 'chosen') !== '1') continue;
      goals.push({ step: stepCands.num(r, 'step'), x: stepCands.num(r, 'goal_x'), y: stepCands.num(r, 'goal_y'), z: stepCands.num(r, 'goal_z') });
    }
  }
  const goalMesh = new THREE.InstancedMesh(new THREE.OctahedronGeometry(0.1), new THREE.MeshLambertMaterial({ color: 0xff8f00 }), Math.max(1, goals.length));
  goals.forEach((g, k) => goalMesh.setMatrixAt(k, new THREE.Matrix4().makeTranslation(g.x, g.y, g.z + 0.05)));
  goalMesh.count = goals.length;
  pathGroup.add(goalMesh);
  if (isPlan && sensing && sensing.rows.length) {
    const sx = sensing.col('x'), sy = sensing.col('y'), sz = sensing.col('z'), syaw = sensing.col('yaw');
    for (let i = 0; i < sx.length; ++i) {
      const a = new THREE.ArrowHelper(new THREE.Vector3(Math.cos(syaw[i]), Math.sin(syaw[i]), 0), new THREE.Vector3(sx[i], sy[i], sz[i]), 0.5, 0x0d47a1, 0.15, 0.1);
      pathGroup.add(a);
    }
  }
  // Frontier clusters (plan): wire boxes, coloured per cluster; the chosen one thicker blue.
  const clusterGroup = new THREE.Group();
  scene.add(clusterGroup);
  if (clusters && clusters.rows.length) {
    clusters.rows.forEach((r, k) => {
      const b = new THREE.Box3(new THREE.Vector3(clusters.num(r, 'min_x'), clusters.num(r, 'min_y'), clusters.num(r, 'min_z')),
        new THREE.Vector3(clusters.num(r, 'max_x'), clusters.num(r, 'max_y'), clusters.num(r, 'max_z')));
      const chosen = clusters.get(r, 'chosen') === '1';
      const color = chosen ? 0x1565c0 : new THREE.Color().setHSL((k * 0.618) % 1, 0.6, 0.5);
      clusterGroup.add(new THREE.Box3Helper(b, color));
    });
  }

  // Candidates (the current step's, or the plan's): spheres coloured by score, others by status.
  const candTable = isPlan ? planCands : stepCands;
  const maxCands = candTable ? candTable.rows.length : 0;
  const candMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(0.09, 12, 8), new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(1, maxCands));
  candMesh.instanceColor = new THREE.InstancedBufferAttribute(new Float32Array(3 * Math.max(1, maxCands)), 3);
  candMesh.count = 0;
  candMesh.frustumCulled = false;
  scene.add(candMesh);
  let shownCands = [];  // rows of candTable shown, in instance order
  function showCandidates(rows) {
    shownCands = rows;
    let smin = Infinity, smax = -Infinity;
    for (const r of rows) {
      const s = candTable.num(r, 'score');
      if (candTable.get(r, 'status') === 'ranked' && Number.isFinite(s)) { smin = Math.min(smin, s); smax = Math.max(smax, s); }
    }
    const m = new THREE.Matrix4(), col = new THREE.Color();
    rows.forEach((r, k) => {
      const chosen = candTable.get(r, 'chosen') === '1';
      const sc = chosen ? 2.0 : 1.0;
      m.makeScale(sc, sc, sc).setPosition(candTable.num(r, 'goal_x'), candTable.num(r, 'goal_y'), candTable.num(r, 'goal_z') + 0.1);
      candMesh.setMatrixAt(k, m);
      const s = candTable.num(r, 'score');
      if (candTable.get(r, 'status') === 'ranked' && Number.isFinite(s)) {
        const v = viridis(smax > smin ? (s - smin) / (smax - smin) : 0.5);
        col.setRGB(v[0], v[1], v[2]);
      } else if (candTable.get(r, 'status') === 'unreachable') col.setRGB(0.86, 0.12, 0.12);
      else col.setRGB(0.6, 0.6, 0.6);
      candMesh.setColorAt(k, col);
    });
    candMesh.count = rows.length;
    candMesh.instanceMatrix.needsUpdate = true;
    if (candMesh.instanceColor) candMesh.instanceColor.needsUpdate = true;
  }
  $('legend').innerHTML = '<span class="sw" style="background:#2e7d32"></span>start' +
    (isPlan ? '<span class="sw" style="background:#0d47a1"></span>chosen path, sensing poses' :
      '<span class="sw" style="background:#0d47a1"></span>path<span class="sw" style="background:#d84315"></span>robot' +
      '<span class="sw" style="background:#ff8f00"></span>step goals') +
    `<span class="sw" style="background:${cssColor(viridis(0))}"></span>low score` +
    `<span class="sw" style="background:${cssColor(viridis(1))}"></span>high score` +
    '<span class="sw" style="background:#db1f1f"></span>unreachable<span class="sw" style="background:#999"></span>other' +
    (outlineObj ? '<span class="sw" style="background:#78909c"></span>ground truth' : '');

  // ---- time ----
  const tEnd = isPlan ? 0 : Math.max(summary.end_time_s || 0,
    metrics && metrics.rows.length ? metrics.num(metrics.rows[metrics.rows.length - 1], 'time_s') : 0,
    cells.times.length ? cells.times[cells.times.length - 1] : 0);
  const slider = $('time');
  slider.max = String(tEnd);
  slider.value = String(tEnd);
  if (isPlan) {
    $('time-box').hidden = true;
    $('chart-entropy').style.display = 'none';
    $('chart-known').style.display = 'none';
  }
  const occNow = new Uint8Array(cells.n);
  const state = { t_s: tEnd, occupied_drawn: 0, known_drawn: 0, free_drawn: 0, step: -1 };
  const mTime = metrics ? metrics.col('time_s') : new Float64Array(0);
  const mEntropy = metrics ? metrics.col('entropy_bits') : new Float64Array(0);
  const mKnown = metrics ? metrics.col('known_fraction') : new Float64Array(0);
  const stepTimes = steps ? steps.col('time_s') : new Float64Array(0);

  function updateMap(t) {
    const nT = meta.replay ? lastAtOrBefore(cells.times, t) + 1 : cells.times.length;
    occupiedAt(cells, nT, occNow);
    const arr = occMesh.instanceMatrix.array, colArr = occMesh.instanceColor.array;
    let k = 0;
    for (let j = 0; j < everOcc.length; ++j) {
      const i = everOcc[j];
      if (!occNow[i]) continue;
      const o = 16 * k;
      arr[o] = 1; arr[o + 1] = 0; arr[o + 2] = 0; arr[o + 3] = 0;
      arr[o + 4] = 0; arr[o + 5] = 1; arr[o + 6] = 0; arr[o + 7] = 0;
      arr[o + 8] = 0; arr[o + 9] = 0; arr[o + 10] = 1; arr[o + 11] = 0;
      arr[o + 12] = (cells.kx[i] + 0.5) * res; arr[o + 13] = (cells.ky[i] + 0.5) * res;
      arr[o + 14] = (cells.kz[i] + 0.5) * res; arr[o + 15] = 1;
      colArr[3 * k] = occColor[3 * j]; colArr[3 * k + 1] = occColor[3 * j + 1]; colArr[3 * k + 2] = occColor[3 * j + 2];
      ++k;
    }
    occMesh.count = k;
    occMesh.instanceMatrix.needsUpdate = true;
    occMesh.instanceColor.needsUpdate = true;
    let known = 0;
    for (let i = 0; i < cells.n; ++i) known += cells.knownAt[i] < nT ? 1 : 0;
    state.occupied_drawn = k;
    state.known_drawn = known;
    state.free_drawn = 0;
    if (freePts.visible) {
      if (!freePos) {
        freePos = new Float32Array(3 * Math.max(1, cells.n));
        freeGeom.setAttribute('position', new THREE.BufferAttribute(freePos, 3).setUsage(THREE.DynamicDrawUsage));
      }
      let f = 0;
      for (let i = 0; i < cells.n; ++i) {
        if (cells.knownAt[i] >= nT || occNow[i]) continue;
        freePos[3 * f] = (cells.kx[i] + 0.5) * res; freePos[3 * f + 1] = (cells.ky[i] + 0.5) * res;
        freePos[3 * f + 2] = (cells.kz[i] + 0.5) * res;
        ++f;
      }
      freeGeom.setDrawRange(0, f);
      freeGeom.attributes.position.needsUpdate = true;
      state.free_drawn = f;
    }
    $('map-counts').textContent = `map at this time: ${known} known cells, ${k} occupied` +
      (meta.cells.free_cells ? '' : ' (free cells not embedded)');
  }

  function updateRobot(t) {
    if (!pathT.length) return;
    const i = Math.max(0, lastAtOrBefore(pathT, t));
    const j = Math.min(pathT.length - 1, i + 1);
    const u = pathT[j] > pathT[i] ? Math.min(1, Math.max(0, (t - pathT[i]) / (pathT[j] - pathT[i]))) : 0;
    const x = pathX[i] + u * (pathX[j] - pathX[i]), y = pathY[i] + u * (pathY[j] - pathY[i]), z = pathZ[i] + u * (pathZ[j] - pathZ[i]);
    let dy = pathYaw[j] - pathYaw[i];
    dy = Math.atan2(Math.sin(dy), Math.cos(dy));
    const yaw = pathYaw[i] + u * dy;
    robot.position.set(x, y, z);
    // The cone points along +y in its own frame: turn it to the heading, lying flat.
    robot.rotation.set(0, 0, yaw - Math.PI / 2);
    if (travelled) travelled.geometry.setDrawRange(0, i + 1);
  }

  // Steps.csv fields the page knows, with labels; every other column is listed as it is.
  const KNOWN = [['step', 'step'], ['time_s', 'planned at (s)'], ['status', 'status'],
    ['candidate', 'chosen candidate'], ['cluster', 'cluster'], ['score', 'score (nats/s)'],
    ['information_nats', 'information (nats)'], ['duration_s', 'duration (s)'],
    ['beams_used', 'beams kept'], ['beams_total', 'beams evaluated'], ['candidates', 'candidates'],
    ['ranked', 'ranked'], ['executed_s', 'executed (s)'], ['ended', 'action ended'],
    ['gain_bits', 'entropy gain (bits)'], ['reason', 'reason']];
  function stepHtml(k) {
    if (!steps || k < 0) return '<h2>Step</h2><div class="small">before the first planning step (the turn in place)</div>';
    const r = steps.rows[k];
    const known = new Set(KNOWN.map((p) => p[0]));
    let h = `<h2>Step ${escapeHtml(steps.get(r, 'step'))} of ${steps.rows.length}</h2><table><tbody>`;
    for (const [name, label] of KNOWN) {
      if (!steps.has(name)) continue;
      let v = steps.get(r, name);
      if (name === 'beams_used' && steps.has('beams_total')) {
        const used = Number(v), total = steps.num(r, 'beams_total');
        let poses = NaN;
        if (stepCands) {
          const row = stepCands.rows.find((c) => stepCands.get(c, 'step') === steps.get(r, 'step') && stepCands.get(c, 'chosen') === '1');
          if (row) poses = stepCands.num(row, 'sensing_poses');
        }
        v = `${v} of ${fmt(total)}` + (poses > 0 ? ` (${fmt(used / poses, 3)} per pose, ${poses} poses)` : '');
      }
      h += `<tr><td>${escapeHtml(label)}</td><td>${escapeHtml(typeof v === 'string' && /^-?[0-9.e+-]+$/.test(v) ? fmt(v) : v)}</td></tr>`;
    }
    const extra = steps.header.filter((c) => !known.has(c));
    if (extra.length) {
      h += '<tr><th colspan="2">more fields</th></tr>';
      for (const c of extra) h += `<tr><td>${escapeHtml(c)}</td><td>${escapeHtml(fmt(steps.get(r, c)) === '-' ? steps.get(r, c) : fmt(steps.get(r, c)))}</td></tr>`;
    }
    return h + '</tbody></table>';
  }

  function candidatesHtml(rows, title) {
    if (!candTable || !rows.length) return '';
    const order = rows.map((r, k) => k).sort((a, b) => {
      const sa = candTable.num(rows[a], 'score'), sb = candTable.num(rows[b], 'score');
      return (Number.isFinite(sb) ? sb : -Infinity) - (Number.isFinite(sa) ? sa : -Infinity);
    });
    let h = `<h2>${escapeHtml(title)} (${rows.length})</h2><table><thead><tr><th>id</th><th>status</th><th>score</th><th>nats</th><th>s</th><th>reason</th></tr></thead><tbody>`;
    for (const k of order) {
      const r = rows[k];
      const chosen = candTable.get(r, 'chosen') === '1';
      h += `<tr data-k="${k}" class="${chosen ? 'chosen' : ''}"><td>${escapeHtml(candTable.get(r, 'id'))}</td><td>${escapeHtml(candTable.get(r, 'status'))}</td>` +
        `<td>${fmt(candTable.get(r, 'score'))}</td><td>${fmt(candTable.get(r, 'information_nats'))}</td><td>${fmt(candTable.get(r, 'duration_s'))}</td><td>${escapeHtml(candTable.get(r, 'reason') || '')}</td></tr>`;
    }
    return h + '</tbody></table>';
  }
  function candidateDetail(k) {
    if (k < 0 || k >= shownCands.length) { $('candidate').innerHTML = ''; return; }
    const r = shownCands[k];
    let h = '<h2>Candidate</h2><table><tbody>';
    candTable.header.forEach((c, i) => { h += `<tr><td>${escapeHtml(c)}</td><td>${escapeHtml(r[i])}</td></tr>`; });
    $('candidate').innerHTML = h + '</tbody></table>';
  }
  function candidateTooltip(r) {
    return ['id', 'status', 'score', 'information_nats', 'duration_s', 'reason']
      .filter((c) => candTable.has(c)).map((c) => `${c}: ${escapeHtml(candTable.get(r, c))}`).join('<br>');
  }

  function drawCharts(t) {
    drawChart($('chart-entropy'), [{ x: mTime, y: mEntropy, color: '#1565c0' }], { title: 'entropy (bits)', cursorX: isPlan ? undefined : t, xMax: tEnd });
    drawChart($('chart-known'), [{ x: mTime, y: mKnown, color: '#2e7d32' }], { title: 'known fraction', cursorX: isPlan ? undefined : t, xMax: tEnd, yMin: 0 });
  }

  let lastStep = -2;
  function setTime(t) {
    t = Math.min(Math.max(Number(t), 0), tEnd);
    state.t_s = t;
    $('time-label').textContent = `${fmt(t, 5)} s of ${fmt(tEnd, 5)} s`;
    updateMap(t);
    updateRobot(t);
    drawCharts(t);
    const k = steps ? lastAtOrBefore(stepTimes, t) : -1;
    state.step = k;
    if (!isPlan && k !== lastStep) {
      lastStep = k;
      $('step').innerHTML = stepHtml(k);
      let rows = [];
      if (stepCands && k >= 0) {
        const sid = steps.get(steps.rows[k], 'step');
        rows = stepCands.rows.filter((r) => stepCands.get(r, 'step') === sid);
      }
      showCandidates(rows);
      $('step').innerHTML += candidatesHtml(rows, 'Candidates of this step');
      $('candidate').innerHTML = '';
    }
    render();
  }

  if (isPlan) {
    const rows = planCands ? planCands.rows : [];
    showCandidates(rows);
    $('step').innerHTML = `<h2>Plan</h2><table><tbody>` +
      Object.entries(summary.counts || {}).map(([k, v]) => `<tr><td>${escapeHtml(k)}</td><td>${escapeHtml(fmt(v))}</td></tr>`).join('') +
      '</tbody></table>' + candidatesHtml(rows, 'Candidates');
    if (summary.chosen) candidateDetail(rows.findIndex((r) => planCands.get(r, 'chosen') === '1'));
  }

  // ---- interaction ----
  $('step').addEventListener('click', (e) => {
    const tr = e.target.closest('tr[data-k]');
    if (tr) candidateDetail(Number(tr.dataset.k));
  });
  const ray = new THREE.Raycaster();
  const tip = $('tooltip');
  function pick(e) {
    const r = canvas.getBoundingClientRect();
    const p = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    ray.setFromCamera(p, camera);
    const hit = candMesh.visible && candMesh.count > 0 ? ray.intersectObject(candMesh)[0] : undefined;
    return hit ? hit.instanceId : -1;
  }
  canvas.addEventListener('pointermove', (e) => {
    const k = pick(e);
    if (k < 0) { tip.hidden = true; return; }
    const r = canvas.getBoundingClientRect();
    tip.style.left = `${e.clientX - r.left + 12}px`;
    tip.style.top = `${e.clientY - r.top + 12}px`;
    tip.innerHTML = candidateTooltip(shownCands[k]);
    tip.hidden = false;
  });
  canvas.addEventListener('click', (e) => { const k = pick(e); if (k >= 0) candidateDetail(k); });
  slider.addEventListener('input', () => setTime(slider.value));
  for (const id of ['chart-entropy', 'chart-known']) {
    $(id).addEventListener('click', (e) => {
      if (isPlan) return;
      const c = $(id), r = c.getBoundingClientRect();
      const x = ((e.clientX - r.left) / r.width) * c.width;
      const L = 58, R = c.width - 8;
      const t = ((x - L) / (R - L)) * tEnd;
      slider.value = String(t);
      setTime(slider.value);
    });
  }
  const toggle = (id, fn) => $(id).addEventListener('change', (e) => { fn(e.target.checked); setTime(state.t_s); });
  toggle('show-occupied', (on) => { occMesh.visible = on; });
  toggle('show-free', (on) => { freePts.visible = on; });
  toggle('show-outline', (on) => { if (outlineObj) outlineObj.visible = on; });
  toggle('show-path', (on) => { pathGroup.visible = on; robot.visible = on && !isPlan && pathT.length > 0; });
  toggle('show-candidates', (on) => { candMesh.visible = on; clusterGroup.visible = on; });

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
    }
  }
  function render() {
    resize();
    renderer.render(scene, camera);
  }
  controls.addEventListener('change', render);
  window.addEventListener('resize', render);

  setTime(tEnd);
  const gl = renderer.getContext();
  window.csqmiReport = {
    /** What the page shows now: the slider's time and the voxels drawn for it. */
    state: () => ({ t_s: state.t_s, occupied_drawn: state.occupied_drawn, known_drawn: state.known_drawn,
      free_drawn: state.free_drawn, step: state.step, kind: meta.kind, replay: !!meta.replay,
      candidates_drawn: candMesh.count, clusters_drawn: clusterGroup.children.length }),
    setTime: (t) => { slider.value = String(t); setTime(slider.value); return window.csqmiReport.state(); },
    webgl2: typeof WebGL2RenderingContext !== 'undefined' && gl instanceof WebGL2RenderingContext,
    tEnd,
  };
  document.body.dataset.ready = '1';
}

main().catch((e) => {
  console.error('csqmi report: ' + (e && e.stack ? e.stack : e));
  document.body.dataset.ready = 'error';
  const d = document.createElement('pre');
  d.textContent = 'This report could not be shown: ' + e;
  document.body.prepend(d);
});
