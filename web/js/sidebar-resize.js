// The sidebar's width and the plots' height are the user's: drag the handle between (or use the
// arrow keys on it), kept in localStorage. The scene and plots refit through their ResizeObservers.

const STEP = 20;

// One handle that sets one length (a CSS variable): dragged with the pointer or moved by arrow
// keys, clamped by `clamp`, and remembered under `key`. `along` reads the pointer's coordinate on
// the axis that makes the length grow; `measure` reads the length as laid out now.
function initHandle({ handle, key, property, clamp, measure, along, growKey, shrinkKey }) {
  const root = document.documentElement;
  const set = (px) => {
    const length = Math.round(clamp(px));
    root.style.setProperty(property, `${length}px`);
    localStorage.setItem(key, String(length));
  };
  const saved = Number(localStorage.getItem(key));
  if (saved) set(saved);
  handle.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    handle.setPointerCapture(e.pointerId);
    handle.classList.add('dragging');
    // Where on the handle it was grabbed: the edge follows the pointer without a jump.
    const offset = along(e) - measure();
    const move = (ev) => set(along(ev) - offset);
    const up = () => {
      handle.classList.remove('dragging');
      handle.removeEventListener('pointermove', move);
      handle.removeEventListener('pointerup', up);
    };
    handle.addEventListener('pointermove', move);
    handle.addEventListener('pointerup', up);
  });
  handle.addEventListener('keydown', (e) => {
    if (e.key === growKey) set(measure() + STEP);
    else if (e.key === shrinkKey) set(measure() - STEP);
  });
}

export function initSidebarResize() {
  const MIN = 280;
  initHandle({
    handle: document.getElementById('sidebar-handle'),
    key: 'guk.sidebar-width',
    property: '--sidebar',
    clamp: (px) => Math.min(Math.max(px, MIN), Math.max(MIN, Math.floor(window.innerWidth * 0.6))),
    measure: () => document.querySelector('.sidebar').getBoundingClientRect().width,
    along: (e) => e.clientX,
    growKey: 'ArrowRight',
    shrinkKey: 'ArrowLeft',
  });
}

export function initPlotsResize() {
  const workspace = document.querySelector('.workspace');
  initHandle({
    handle: document.getElementById('plots-handle'),
    key: 'guk.plots-height',
    property: '--plots-h',
    clamp: (px) => Math.min(Math.max(px, 140), workspace.getBoundingClientRect().height - 200),
    measure: () => document.querySelector('.plots').getBoundingClientRect().height,
    // The plots sit below their handle: dragging up makes them taller.
    along: (e) => -e.clientY,
    growKey: 'ArrowUp',
    shrinkKey: 'ArrowDown',
  });
}
