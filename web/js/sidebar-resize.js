// The sidebar's width and the plots' height are the user's: drag the handle between (or use the
// arrow keys on it), kept in localStorage. The scene and plots refit through their ResizeObservers.

const KEY = 'guk.sidebar-width';
const MIN = 280;

export function initSidebarResize() {
  const handle = document.getElementById('sidebar-handle');
  const root = document.documentElement;
  const max = () => Math.max(MIN, Math.floor(window.innerWidth * 0.6));
  const set = (px) => {
    const w = Math.round(Math.min(Math.max(px, MIN), max()));
    root.style.setProperty('--sidebar', `${w}px`);
    return w;
  };
  const saved = Number(localStorage.getItem(KEY));
  if (saved) set(saved);
  handle.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    handle.setPointerCapture(e.pointerId);
    handle.classList.add('dragging');
    // Where on the handle it was grabbed: the edge follows the pointer without a jump.
    const offset = e.clientX - document.querySelector('.sidebar').getBoundingClientRect().width;
    const move = (ev) => localStorage.setItem(KEY, String(set(ev.clientX - offset)));
    const up = () => {
      handle.classList.remove('dragging');
      handle.removeEventListener('pointermove', move);
      handle.removeEventListener('pointerup', up);
    };
    handle.addEventListener('pointermove', move);
    handle.addEventListener('pointerup', up);
  });
  handle.addEventListener('keydown', (e) => {
    if (e.key !== 'ArrowLeft' && e.key !== 'ArrowRight') return;
    const now = document.querySelector('.sidebar').getBoundingClientRect().width;
    localStorage.setItem(KEY, String(set(now + (e.key === 'ArrowRight' ? 20 : -20))));
  });
}

const PLOTS_KEY = 'guk.plots-height';

export function initPlotsResize() {
  const handle = document.getElementById('plots-handle');
  const root = document.documentElement;
  const workspace = document.querySelector('.workspace');
  const set = (px) => {
    const total = workspace.getBoundingClientRect().height;
    const h = Math.round(Math.min(Math.max(px, 140), total - 200));
    root.style.setProperty('--plots-h', `${h}px`);
    return h;
  };
  const saved = Number(localStorage.getItem(PLOTS_KEY));
  if (saved) set(saved);
  handle.addEventListener('pointerdown', (e) => {
    e.preventDefault();
    handle.setPointerCapture(e.pointerId);
    handle.classList.add('dragging');
    const start = document.querySelector('.plots').getBoundingClientRect().height;
    const y0 = e.clientY;
    const move = (ev) => localStorage.setItem(PLOTS_KEY, String(set(start + y0 - ev.clientY)));
    const up = () => {
      handle.classList.remove('dragging');
      handle.removeEventListener('pointermove', move);
      handle.removeEventListener('pointerup', up);
    };
    handle.addEventListener('pointermove', move);
    handle.addEventListener('pointerup', up);
  });
  handle.addEventListener('keydown', (e) => {
    if (e.key !== 'ArrowUp' && e.key !== 'ArrowDown') return;
    const now = document.querySelector('.plots').getBoundingClientRect().height;
    localStorage.setItem(PLOTS_KEY, String(set(now + (e.key === 'ArrowUp' ? 20 : -20))));
  });
}
