// The left/right colours for canvas and SVG drawing, read from app.css (the one definition).

function cssVar(name, fallback) {
  const v = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
  return v || fallback;
}

/** {left, right, leftTint, rightTint, walk, walkEdge, fg, muted, line} as CSS colour strings. */
export function palette() {
  return {
    left: cssVar('--left', '#0072b2'),
    right: cssVar('--right', '#b85000'),
    leftTint: cssVar('--left-tint', '#e3f0f9'),
    rightTint: cssVar('--right-tint', '#f9ebe0'),
    walk: cssVar('--walk', 'rgba(0,158,115,0.13)'),
    walkEdge: cssVar('--walk-edge', '#1b7a5e'),
    fg: cssVar('--fg', '#1b1f24'),
    muted: cssVar('--muted', '#4d5561'),
    line: cssVar('--line', '#d3d9e0'),
  };
}

/** The colour of a turn direction ("left" | "right"). */
export function directionColor(direction, p = palette()) {
  return direction === 'left' ? p.left : p.right;
}
