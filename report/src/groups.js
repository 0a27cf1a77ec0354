// Which plot a recorded column goes to. One rule list, used by the page and by the browser test.
// A name not matched directly but ending in _ref, _est, _meas, _cmd, _sp or _err (optionally
// followed by digits) joins the group of its base name (gamma_est -> pitch, x_dot_ref -> speeds);
// u_cmd* are inputs; anything else goes to "other".

export const GROUPS = [
  { key: 'position', title: 'Position x, y', match: (n) => n === 'x' || n === 'y' },
  { key: 'heading', title: 'Heading θ, θ̇', match: (n) => /^theta(_dot)?$/.test(n) },
  { key: 'pitch', title: 'Pitch γ, γ̇', match: (n) => /^gamma(_dot|_wrapped)?$/.test(n) },
  { key: 'speed', title: 'Speeds u, ẋ, ẏ', match: (n) => n === 'u' || n === 'x_dot' || n === 'y_dot' },
  { key: 'wheels', title: 'Wheel angles and rates φ', match: (n) => /^phi\d*(_dot)?$/.test(n) },
  { key: 'inputs', title: 'Inputs τ, V', match: (n) => /^(tau|V)\d*$/.test(n) || /^u_cmd/.test(n) },
  { key: 'motors', title: 'Motors: currents, shaft speeds, power', match: (n) => /^(i\d+|omega_m\d*|P_el)$/.test(n) },
  { key: 'energy', title: 'Energies', match: (n) => /^E_/.test(n) },
  { key: 'forces', title: 'Contact forces and needed friction', match: (n) => /^(N\d+|F_\w+|mu\d*)$/.test(n) },
  { key: 'contacts', title: 'Wheel floor contact points', match: (n) => /^[xy]_c\d*$/.test(n) },
];

export const OTHER = { key: 'other', title: 'Other signals' };

const SUFFIX = /^(.+)_(ref|est|meas|cmd|sp|err)\d*$/;

export function groupOf(name) {
  for (const g of GROUPS) if (g.match(name)) return g.key;
  const m = SUFFIX.exec(name);
  if (m) {
    const base = groupOf(m[1]);
    if (base !== OTHER.key) return base;
  }
  return OTHER.key;
}

/** The groups present among `names` (column names without t), in display order. */
export function groupsPresent(names) {
  const keys = new Set(names.map(groupOf));
  return [...GROUPS, OTHER].filter((g) => keys.has(g.key));
}
