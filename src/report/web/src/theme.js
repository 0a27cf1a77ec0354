// The colours and dash patterns of the plots and the 3-D view, as the page data gives them
// (data.palette, from twip::report::DisplayRulesJson: the static figures use the same).
const theme = { runs: [], signals: [], dashes: [] };

/** Takes data.palette: {runs, signals: ['#rrggbb', ...], dashes: ['', '7,4', ...]}. */
export function setTheme(palette) {
  theme.runs = palette.runs;
  theme.signals = palette.signals;
  theme.dashes = palette.dashes.map((d) => (d ? d.split(',').map(Number) : []));
}

/** The colour of run i (or of series colour index i). */
export const runColour = (i) => theme.runs[i % theme.runs.length];
/** The colour of signal i of a one-run time plot. */
export const signalColour = (i) => theme.signals[i % theme.signals.length];
/** Dash pattern i as uPlot takes it ([] solid). */
export const dashOf = (i) => theme.dashes[i % theme.dashes.length];
