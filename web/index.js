// The index page of a `csqmi compare` directory: the comparison table, every run's entropy and
// known-fraction curves, and a link to each run's own report. csqmi::report prepends common.js.
const $ = (id) => document.getElementById(id);

const POLICY_COLORS = { csqmi: '#1565c0', frontier: '#e65100', mi: '#2e7d32' };

async function main() {
  const S = await loadBundle();
  const meta = S.json('meta.json');
  const runs = S.json('runs.json') || [];
  const comparison = csvSection(S, 'comparison.csv');
  if (comparison) {
    let h = '<table><thead><tr>' + comparison.header.map((c) => `<th>${escapeHtml(c)}</th>`).join('') + '</tr></thead><tbody>';
    for (const r of comparison.rows) h += '<tr>' + r.map((v, i) => `<td>${i === 0 ? escapeHtml(v) : fmt(v)}</td>`).join('') + '</tr>';
    $('comparison').innerHTML = h + '</tbody></table>';
  }
  const entropy = [], known = [];
  const seen = new Set();
  for (const e of meta.runs) {
    const m = csvSection(S, e.dir + '/metrics.csv');
    if (!m) continue;
    const policy = e.dir.replace(/^seed[0-9]+_/, '');
    const color = POLICY_COLORS[policy] || '#555';
    const label = seen.has(policy) ? '' : policy;
    seen.add(policy);
    entropy.push({ x: m.col('time_s'), y: m.col('entropy_bits'), color, label });
    known.push({ x: m.col('time_s'), y: m.col('known_fraction'), color, label });
  }
  drawChart($('chart-entropy'), entropy, { title: 'entropy (bits)', legend: true });
  drawChart($('chart-known'), known, { title: 'known fraction', legend: true, yMin: 0 });
  const cols = ['seed', 'policy', 'stop_reason', 'end_time_s', 't90_common_s', 't95_common_s', 'distance_m', 'steps', 'final_known_fraction', 'planning_per_step_s', 'beams_kept_per_pose'];
  let h = '<table><thead><tr><th>report</th>' + cols.map((c) => `<th>${escapeHtml(c)}</th>`).join('') + '</tr></thead><tbody>';
  runs.forEach((r, k) => {
    const e = meta.runs[k] || {};
    const link = e.report ? `<a href="${escapeHtml(e.report)}">${escapeHtml(e.dir)}</a>` : escapeHtml(e.dir || '');
    h += `<tr><td>${link}</td>` + cols.map((c) => `<td>${typeof r[c] === 'number' ? fmt(r[c]) : escapeHtml(r[c] === null || r[c] === undefined ? '-' : r[c])}</td>`).join('') + '</tr>';
  });
  $('runs').innerHTML = h + '</tbody></table>';
  $('notes').innerHTML = (meta.notes || []).map((n) => `<div>${escapeHtml(n)}</div>`).join('');
  window.csqmiReport = { state: () => ({ kind: 'compare', runs: runs.length }) };
  document.body.dataset.ready = '1';
}

main().catch((e) => {
  console.error('csqmi report: ' + (e && e.stack ? e.stack : e));
  document.body.dataset.ready = 'error';
});
