// What the viewer's modules share: the channels' colours and the short form of enum names.

// The colour of each channel (R1), for gaze rays, focus glows, chips and chart bands.
export const SOURCE_COLORS = {
  immediate: 0xff5a4e,
  monitor: 0xffb347,
  undirected: 0x6fb7ff,
  peripheral: 0x7ee08a,
  unspecified: 0x8a93a3,
};

/// SOURCE_UNDIRECTED -> undirected (the prefix given).
export const short = (name, prefix) => (name ?? '').replace(prefix, '').toLowerCase();
