// The page's data: the JSON twip embeds in <script id="twip-data"> (twip::report::ReportData and,
// on a reproduction page, "reproduction" and "verdict_words"), checked for its layout version,
// with each column's times decoded.
export const SCHEMA_VERSION = 1;

// Each column keeps its own points; their times are the run's "t" at the positions in "i",
// delta-encoded. A reproduction page has no "i": its figures carry their own data.
function decodeTimes(run) {
  for (const col of run.columns) {
    if (!col.i) continue;
    const t = new Array(col.i.length);
    let p = 0;
    for (let k = 0; k < t.length; k++) {
      p += col.i[k];
      t[k] = run.t[p];
    }
    col.t = t;
  }
}

export function readPageData() {
  const data = JSON.parse(document.getElementById('twip-data').textContent);
  if (data.schema_version !== SCHEMA_VERSION) {
    throw new Error(`the page data has layout version ${data.schema_version}, ` +
      `this front end reads version ${SCHEMA_VERSION}`);
  }
  for (const run of data.runs) decodeTimes(run);
  return data;
}
