// Every message the user should know about goes through here, into one area at the foot of the
// scene (never over the tool row and its region form): newest first, each dismissable, an error
// kept until dismissed, a success (showSuccess) hidden after SUCCESS_MS. Repeats of the same text
// are counted on one banner instead of stacking; past MAX_SHOWN the oldest go.

const container = () => document.getElementById('errors');
const shown = new Map(); // text -> {element, count}
let offline = false;     // the server is away: the top bar says so, its failures are not banners
const SUCCESS_MS = 4000;
const MAX_SHOWN = 5;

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
    container().prepend(existing.element);
    shown.delete(key);
    shown.set(key, existing); // the newest again, last to go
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
  add(key, banner, { network: unreachable(error) });
}

// A success ("Saved as #4"): shown at the top of the area and gone after SUCCESS_MS.
export function showSuccess(message, context = '') {
  const key = `ok|${context}|${message}`;
  shown.get(key)?.element.remove();
  shown.delete(key);
  const banner = document.createElement('div');
  banner.className = 'message-banner success';
  banner.setAttribute('role', 'status');
  const head = document.createElement('b');
  head.textContent = context;
  const text = document.createElement('span');
  text.textContent = message;
  banner.append(head, text);
  add(key, banner);
  setTimeout(() => dismiss(key, banner), SUCCESS_MS);
}

function dismiss(key, banner) {
  banner.remove();
  if (shown.get(key)?.element === banner) shown.delete(key);
}

// Puts a banner first in the area with its count and close button; the oldest past MAX_SHOWN go.
function add(key, banner, { network = false } = {}) {
  const count = document.createElement('span');
  count.className = 'count';
  const close = document.createElement('button');
  close.className = 'close';
  close.title = 'Dismiss';
  close.textContent = '×';
  close.addEventListener('click', () => dismiss(key, banner));
  banner.append(count, close);
  container().prepend(banner);
  shown.set(key, { element: banner, count: 1, network });
  for (const [oldKey, { element }] of [...shown].slice(0, Math.max(0, shown.size - MAX_SHOWN))) dismiss(oldKey, element);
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
