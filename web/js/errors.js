// Every error the user should know about goes through here: a banner that stays until dismissed.
// Repeats of the same text are counted on one banner instead of stacking.

const container = () => document.getElementById('errors');
const shown = new Map(); // text -> {element, count}
let offline = false;     // the server is away: the top bar says so, its failures are not banners

// A failure that only says the server cannot be reached (fetch failed, the stream dropped).
const unreachable = (error) => error?.name === 'ApiError' && (error.code === 'network' || error.code === 'stream_closed');

export function setOffline(flag) {
  offline = flag;
  if (!flag) return;
  for (const [key, { element, network }] of shown) {
    if (!network) continue;
    element.remove();
    shown.delete(key);
  }
}

function describe(error) {
  if (error && error.name === 'ApiError') {
    let title = `Server error (${error.status} ${error.code})`;
    if (error.status === 'ws') title = error.code === 'stream_closed' ? 'Stream lost' : `Refused (${error.code})`;
    return { title, message: error.message, path: error.path };
  }
  if (error instanceof Error) return { title: 'Error', message: error.message, path: null };
  return { title: 'Error', message: String(error), path: null };
}

export function showError(error, context = '') {
  if (offline && unreachable(error)) {
    console.warn(`[guk] ${context}: ${error.message} (server unreachable)`);
    return;
  }
  const { title, message, path } = describe(error);
  const key = `${context}|${title}|${message}|${path}`;
  console.warn(`[guk] ${context} ${title}: ${message}${path ? ` at ${path}` : ''}`);
  const existing = shown.get(key);
  if (existing) {
    existing.count += 1;
    existing.element.querySelector('.count').textContent = `×${existing.count}`;
    return;
  }
  const banner = document.createElement('div');
  banner.className = 'error-banner';
  const head = document.createElement('b');
  head.textContent = context ? `${context}: ${title}` : title;
  const text = document.createElement('span');
  text.textContent = message;
  banner.append(head, text);
  if (path) {
    const p = document.createElement('span');
    p.className = 'path';
    p.textContent = path;
    banner.append(' at ', p);
  }
  const count = document.createElement('span');
  count.className = 'count';
  const close = document.createElement('button');
  close.className = 'close';
  close.title = 'Dismiss';
  close.textContent = '×';
  close.addEventListener('click', () => {
    banner.remove();
    shown.delete(key);
  });
  banner.append(count, close);
  container().append(banner);
  shown.set(key, { element: banner, count: 1, network: unreachable(error) });
}

export function clearErrors() {
  for (const { element } of shown.values()) element.remove();
  shown.clear();
}

// Runs an async action and reports its failure; returns undefined when it failed.
export async function reported(context, action) {
  try {
    return await action();
  } catch (error) {
    showError(error, context);
    return undefined;
  }
}
