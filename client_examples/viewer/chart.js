// The viewer's strip chart (R20-R25 made visible): a character's eye (in the head), head
// and shoulder yaw over its last CHART_SECONDS above, eye and head pitch below, over bands
// of its looks in their channel's colour (lighter for a glance), each blink ticked red.
import { SOURCE_COLORS, short } from './common.js';

// The strip chart: how much history, and the colour of each trace.
export const CHART_SECONDS = 10;
const CHART_TRACES = [
  ['shoulders', '#b88cf0'],
  ['eyes', '#57d07a'],
  ['head', '#ff9d45'],
];

/// Appends a frame's sample to its character's history (`state.history`), counting the
/// blinks it begins (`state.blinksSeen`), and drops what is older than CHART_SECONDS.
export function recordSample(state, f, t) {
  const samples = (state.history[f.character_id] ??= []);
  const lid = Math.max(f.left_lid_closure ?? 0, f.right_lid_closure ?? 0);
  const previous = samples[samples.length - 1];
  if (lid > 0.5 && !(previous?.lid > 0.5)) state.blinksSeen[f.character_id] = (state.blinksSeen[f.character_id] ?? 0) + 1;
  samples.push({
    t,
    eyes: [(f.left_eye.yaw_deg + f.right_eye.yaw_deg) / 2, (f.left_eye.pitch_deg + f.right_eye.pitch_deg) / 2],
    head: [(f.shoulder_yaw_deg ?? 0) + f.head.yaw_deg, f.head.pitch_deg],
    shoulders: [f.shoulder_yaw_deg ?? 0, null],
    lid,
    look: short(f.look, 'LOOK_CLASS_'),
    source: short(f.source, 'SOURCE_'),
    seq: f.look_seq,
  });
  while (samples.length && samples[0].t < t - CHART_SECONDS) samples.shift();
}

const hex = (n, alpha) => `rgba(${(n >> 16) & 255},${(n >> 8) & 255},${n & 255},${alpha})`;

/// Draws the selected character's history into `canvas`; returns what it drew.
export function drawChart(canvas, samples) {
  // Drawn at the screen's resolution, so the traces stay crisp.
  const scale = window.devicePixelRatio || 1;
  if (canvas.width !== Math.round(canvas.clientWidth * scale)) {
    canvas.width = Math.round(canvas.clientWidth * scale);
    canvas.height = Math.round(canvas.clientHeight * scale);
  }
  const g = canvas.getContext('2d');
  const { width, height } = canvas;
  g.clearRect(0, 0, width, height);
  if (samples.length < 2) return null;
  const end = samples[samples.length - 1].t;
  const x = (t) => width - ((end - t) / CHART_SECONDS) * width;
  // Two panels: yaw (+-120 deg) above, pitch (+-60 deg) below.
  const panels = [
    { index: 0, top: 0, range: 120 },
    { index: 1, top: height / 2, range: 60 },
  ];
  const h = height / 2 - 4;
  for (const panel of panels) {
    const y = (deg) => panel.top + h / 2 - (Math.max(-panel.range, Math.min(panel.range, deg)) / panel.range) * (h / 2);
    // Bands: each look in its channel's colour, lighter for a glance.
    let start = 0;
    for (let i = 1; i <= samples.length; i++) {
      if (i < samples.length && samples[i].seq === samples[start].seq) continue;
      const s = samples[start];
      g.fillStyle = hex(SOURCE_COLORS[s.source] ?? SOURCE_COLORS.unspecified, s.look === 'glance' ? 0.12 : 0.26);
      g.fillRect(x(s.t), panel.top, x(samples[i - 1].t) - x(s.t) + 1, h);
      start = i;
    }
    g.strokeStyle = '#3a414c';
    g.beginPath();
    g.moveTo(0, y(0));
    g.lineTo(width, y(0));
    g.stroke();
    for (const [name, colour] of CHART_TRACES) {
      if (samples[0][name][panel.index] === null) continue;
      g.strokeStyle = colour;
      g.lineWidth = (name === 'head' ? 2 : 1.5) * scale;
      g.beginPath();
      samples.forEach((s, i) => (i ? g.lineTo(x(s.t), y(s[name][panel.index])) : g.moveTo(x(s.t), y(s[name][panel.index]))));
      g.stroke();
    }
    g.fillStyle = '#8a93a3';
    g.font = '11px system-ui';
    g.fillText(panel.index ? 'pitch' : 'yaw', 4, panel.top + 12);
  }
  // Blinks: a red tick along the top while the lids are more than half shut.
  g.fillStyle = '#ff4d4d';
  for (const s of samples) if (s.lid > 0.5) g.fillRect(x(s.t) - 1, 0, 3, 8);
  return { samples: samples.length, seconds: end - samples[0].t };
}
