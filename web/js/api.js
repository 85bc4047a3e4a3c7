// REST client for guk serve (DESIGN §4, §5). Every non-2xx answer becomes an ApiError carrying the
// server's {"error": {code, message, path}}; callers decide where to show it.

export class ApiError extends Error {
  constructor(status, code, message, path = null, body = null) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.path = path;
    this.body = body;
  }
}

async function parseBody(response) {
  const text = await response.text();
  if (!text) return null;
  try {
    return JSON.parse(text);
  } catch {
    return text;
  }
}

// Access token (guk serve --token): asked for once, on the first 401, and kept for this browser
// session only (sessionStorage), then sent as `Authorization: Bearer …`; a WebSocket or a link,
// which cannot carry that header, gets it as ?token=… (see withToken).
const TOKEN_KEY = 'guk-token';

export function authToken() {
  try {
    return sessionStorage.getItem(TOKEN_KEY) || '';
  } catch {
    return '';
  }
}

export function withToken(url) {
  const token = authToken();
  if (!token) return url;
  return `${url}${url.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}`;
}

let tokenPrompt = null;  // one prompt at a time, however many requests were refused

function askToken(wrong) {
  if (!tokenPrompt) {
    tokenPrompt = Promise.resolve().then(() => {
      const text = window.prompt(wrong ? 'That token was refused. Access token for this guk server:'
        : 'This guk server needs its access token (guk serve --token):');
      if (text) sessionStorage.setItem(TOKEN_KEY, text.trim());
      return Boolean(text);
    }).finally(() => { tokenPrompt = null; });
  }
  return tokenPrompt;
}

async function request(method, url, body, retried = false) {
  const init = { method, headers: {} };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = typeof body === 'string' ? body : JSON.stringify(body);
  }
  const token = authToken();
  if (token) init.headers.Authorization = `Bearer ${token}`;
  let response;
  try {
    response = await fetch(url, init);
  } catch (error) {
    throw new ApiError(0, 'network', `cannot reach the server (${method} ${url}): ${error.message}`);
  }
  // A token another request has just been given is tried before asking again.
  if (response.status === 401 && !retried && (authToken() !== token || await askToken(Boolean(token)))) {
    return request(method, url, body, true);
  }
  const data = await parseBody(response);
  if (!response.ok) {
    const e = data && typeof data === 'object' ? data.error : null;
    if (e) throw new ApiError(response.status, e.code || 'error', e.message || response.statusText, e.path ?? null, data);
    const text = typeof data === 'string' && data ? data.slice(0, 300) : response.statusText;
    throw new ApiError(response.status, 'http_error', `${method} ${url}: ${text}`, null, data);
  }
  return data;
}

function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null) q.set(k, String(v));
  const s = q.toString();
  return s ? `?${s}` : '';
}

export const api = {
  health: () => request('GET', '/api/health'),
  openapi: () => request('GET', '/api/openapi.json'),
  presets: () => request('GET', '/api/presets'),
  preset: (name) => request('GET', `/api/presets/${encodeURIComponent(name)}`),

  // Validation answers with diagnostics; an invalid scenario may come back as a 4xx whose body is
  // still diagnostics (`errors`), or as a plain error object: both become {valid: false, errors}.
  async validate(scenarioText) {
    try {
      return await request('POST', '/api/scenarios/validate', scenarioText);
    } catch (error) {
      if (!(error instanceof ApiError) || error.status < 400 || error.status >= 500) throw error;
      const body = error.body;
      if (body && Array.isArray(body.errors)) return body;
      if (body && body.diagnostics && Array.isArray(body.diagnostics.errors)) return body.diagnostics;
      return { valid: false, errors: [{ path: error.path || '', message: error.message }], warnings: [] };
    }
  },

  // q₀ʳ(t) and hᵢ(t) evaluated by the engine over [from, to] (api_trajectory.cc).
  trajectory: (scenario, window) => request('POST', '/api/scenarios/trajectory', { scenario, ...window }),
  saveScenario: (scenario, name) => request('POST', '/api/scenarios', { scenario, name }),
  scenarios: (limit = 200) => request('GET', `/api/scenarios${query({ limit })}`),
  scenario: (id) => request('GET', `/api/scenarios/${id}`),
  createRun: (scenario, mode) => request('POST', '/api/runs', { scenario, mode }),
  runs: (limit = 100, offset = 0) => request('GET', `/api/runs${query({ limit, offset })}`),
  run: (id) => request('GET', `/api/runs/${id}`),
  deleteRun: (id) => request('DELETE', `/api/runs/${id}`),
  samples: (id, { from, to, stride } = {}) =>
    request('GET', `/api/runs/${id}/samples${query({ format: 'json', from, to, stride })}`),
  csvUrl: (id) => withToken(`/api/runs/${id}/samples?format=csv`),
  samplesUrl: (id) => `/api/runs/${id}/samples?format=json`,
  // {columns, rows} from a samples URL as given (samplesUrl, a stream hello's history.samples_url).
  samplesAt: (url) => request('GET', url),
  // A run's stored events, [{t, cmd, params}] in order (DESIGN §5); callers get that list only.
  events: async (id) => {
    const url = `/api/runs/${id}/events`;
    const answer = await request('GET', url);
    if (!Array.isArray(answer)) throw new ApiError(200, 'bad_response', `GET ${url}: expected a list of events, got ${typeof answer}`);
    return answer;
  },
  // The WebSocket of a run's stream (DESIGN §4): fps, and query: more of its parameters (the
  // binary frame format, frame-decoder.js); a token goes as ?token=…, which a WebSocket can carry.
  stream: (id, fps, query = '') => {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    return new WebSocket(withToken(`${scheme}://${location.host}/api/runs/${id}/stream?fps=${fps}${query ? `&${query}` : ''}`));
  },
  // The run's verdict on a command: a set answers {applied, t} (200) or is refused (an ApiError).
  control: (id, command) => request('POST', `/api/runs/${id}/control`, command),
  // definition: {points: […]}, {grid: {…}} or {random: {count, seed, …}}; more: executor, name.
  createSweep: (scenario, definition, more = {}) => request('POST', '/api/sweeps', { scenario, ...definition, ...more }),
  sweep: (id) => request('GET', `/api/sweeps/${id}`),
  sweepSummary: (id) => request('GET', `/api/sweeps/${id}/summary${query({ format: 'json' })}`),
};
