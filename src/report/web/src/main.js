// twip's report pages: reads the data twip embeds in the page (data.js) and builds the run report
// (runreport.js) or, when the data holds a reproduction or a region-of-attraction map, the page of
// experiments, figures and claim tables (reproduce.js). window.twipReport (api.js) exposes what
// the browser tests check.
import 'uplot/dist/uPlot.min.css';
import './style.css';
import { api, mark, markReady } from './api.js';
import { readPageData } from './data.js';
import { h } from './dom.js';
import { buildReproduction } from './reproduce.js';
import { buildRunReport } from './runreport.js';
import { setTheme } from './theme.js';

function main() {
  mark('start');
  const data = readPageData();
  setTheme(data.palette);
  mark('parsed');
  const app = document.getElementById('app');
  app.textContent = '';
  if (data.reproduction) buildReproduction(app, data);
  else buildRunReport(app, data);
  markReady(data.runs);
}

try {
  main();
} catch (e) {
  api.error = String((e && e.stack) || e);
  const app = document.getElementById('app');
  app.prepend(h('pre', { class: 'error', text: `The report could not be built: ${api.error}` }));
  console.error(e);
}
