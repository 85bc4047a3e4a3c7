// guk's Foxglove WebSocket and MCAP files judged by implementations nobody here wrote, from npm
// (web/package.json's devDependencies): @foxglove/ws-protocol's client subscribes to a live run
// on /foxglove, @mcap/core reads the files of GET /api/runs/ID/export.mcap and
// `guk run --mcap`, and ajv validates every JSON message against the schemas @foxglove/schemas
// publishes. Each message is compared with the run's stored samples (GET …/samples).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { startServer, api, until, loadPreset, repo, binary } from '../web/harness.mjs';

const require = createRequire(path.join(repo, 'web', 'package.json'));
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
const foxgloveSchemas = require('@foxglove/schemas/jsonschema');
const Ajv = require('ajv');
const WebSocket = require('ws');

const TOKEN = 'foxglove-test-token';
const decoder = new TextDecoder();
const ajv = new Ajv({ strict: false, allErrors: true });
const metricsSchema = JSON.parse(fs.readFileSync(path.join(repo, 'server/foxglove/schemas/guk.FormationMetrics.json'), 'utf8'));
const validators = {
  'foxglove.SceneUpdate': ajv.compile(foxgloveSchemas.SceneUpdate),
  'foxglove.FrameTransforms': ajv.compile(foxgloveSchemas.FrameTransforms),
  'guk.FormationMetrics': ajv.compile(metricsSchema),
};
const KINDS = ['scene', 'transforms', 'metrics', 'leader_path'];

let server;
before(async () => { server = await startServer({ env: { GUK_TOKEN: TOKEN } }); });
after(async () => { await server?.stop(); });

// paper-fig3 (leader and one follower, a reference path, the region) cut to `t_end` seconds.
function shortFig3(tEnd) {
  const scenario = loadPreset('paper-fig3');
  scenario.sim.t_end = tEnd;
  return scenario;
}

function wsUrl(query = `?token=${TOKEN}`) {
  return `${server.url.replace(/^http/, 'ws')}foxglove${query}`;
}

// The stored samples of a run by frame time: t → rows (robot order), each {x, y, theta, …}.
async function samplesByTime(id) {
  const samples = await api(server.url, 'GET', `/api/runs/${id}/samples?format=json`, null, { token: TOKEN });
  const byTime = new Map();
  for (const row of samples.rows) {
    const named = Object.fromEntries(samples.columns.map((c, k) => [c, row[k]]));
    if (!byTime.has(named.t)) byTime.set(named.t, []);
    byTime.get(named.t)[named.robot] = named;
  }
  return byTime;
}

function timeNs(t) { return BigInt(Math.round(t * 1e9)); }

// A message's content compared with the frame's samples: positions and values bit for bit
// (JSON keeps the shortest round-trip form of each double), the quaternion of θ and the sums to
// 1e-15 relative (Math.sin, Math.hypot and the order of a sum are not the engine's).
function checkMessage(kind, message, rows, what) {
  const close = (a, b, label) => assert.ok(Math.abs(a - b) <= 1e-15 * Math.max(1, Math.abs(b)), `${what} ${label}: ${a} vs ${b}`);
  if (kind === 'transforms') {
    assert.equal(message.transforms.length, rows.length, `${what}: a transform per robot`);
    message.transforms.forEach((tf, i) => {
      assert.equal(tf.parent_frame_id, 'world');
      assert.match(tf.child_frame_id, new RegExp(`/robot_${i}$`));
      assert.equal(tf.translation.x, rows[i].x, `${what} robot ${i} x`);
      assert.equal(tf.translation.y, rows[i].y, `${what} robot ${i} y`);
      close(tf.rotation.z, Math.sin(rows[i].theta / 2), `robot ${i} rotation.z`);
      close(tf.rotation.w, Math.cos(rows[i].theta / 2), `robot ${i} rotation.w`);
    });
  } else if (kind === 'scene') {
    const robots = message.entities.find((e) => e.id === 'robots');
    assert.equal(robots.arrows.length, rows.length, `${what}: an arrow per robot`);
    robots.arrows.forEach((arrow, i) => {
      assert.equal(arrow.pose.position.x, rows[i].x, `${what} arrow ${i} x`);
      assert.equal(arrow.pose.position.y, rows[i].y, `${what} arrow ${i} y`);
      close(arrow.pose.orientation.z, Math.sin(rows[i].theta / 2), `arrow ${i} orientation.z`);
    });
    const region = message.entities.find((e) => e.id === 'region');
    assert.equal(region.lines.length, 2, `${what}: the outer and the inner box`);
  } else if (kind === 'metrics') {
    assert.equal(message.t, rows[0].t);
    assert.equal(message.region_active, rows[0].region_active === 1, `${what} region_active`);
    for (const key of ['e_norm', 'uce_r', 'uce_l', 'uci_r', 'uci_l']) {
      assert.deepEqual(message[key], rows.map((r) => r[key]), `${what} ${key}`);
    }
    close(message.e_norm_total, rows.reduce((s, r) => s + r.e_norm, 0), 'e_norm_total');
    let nearest = Infinity;
    for (let i = 0; i < rows.length; i++) {
      for (let j = i + 1; j < rows.length; j++) nearest = Math.min(nearest, Math.hypot(rows[i].x - rows[j].x, rows[i].y - rows[j].y));
    }
    close(message.min_robot_distance, nearest, 'min_robot_distance');
  }
}

function validate(schemaName, message, what) {
  const valid = validators[schemaName];
  assert.ok(valid(message), `${what} is not a valid ${schemaName}: ${ajv.errorsText(valid.errors)}`);
}

// Opens /foxglove with the ws package; resolves with the HTTP status of a refused upgrade.
function refusedStatus(url, options = {}) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], options);
    ws.on('open', () => { ws.close(); reject(new Error(`${url} was accepted`)); });
    ws.on('unexpected-response', (_req, res) => { resolve(res.statusCode); ws.terminate(); });
    ws.on('error', () => {});
  });
}

test('the Foxglove WebSocket takes the token and origin rules of the other WebSocket, and only its subprotocol', async () => {
  assert.equal(await refusedStatus(wsUrl('')), 401, 'no token');
  assert.equal(await refusedStatus(wsUrl('?token=wrong')), 401, 'a wrong token');
  assert.equal(await refusedStatus(wsUrl(), { origin: 'http://elsewhere.example' }), 403, 'a foreign origin');
  const status = await new Promise((resolve) => {
    const ws = new WebSocket(wsUrl(), ['some.other.protocol']);
    ws.on('unexpected-response', (_req, res) => { resolve(res.statusCode); ws.terminate(); });
    ws.on('open', () => resolve('open'));
    ws.on('error', () => {});
  });
  assert.equal(status, 400, 'an upgrade without foxglove.websocket.v1');
});

test('@foxglove/ws-protocol subscribes to a live run and gets its frames as valid Foxglove messages, then the channels go', async () => {
  const ws = new WebSocket(wsUrl(), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const serverInfo = new Promise((resolve) => client.on('serverInfo', resolve));
  const channels = new Map(); // id → channel
  const received = []; // {channel, timestamp, message}
  const subscriptions = new Map(); // subscription id → channel
  const unadvertised = new Set();
  const errors = [];
  client.on('error', (e) => errors.push(e));
  client.on('status', (s) => errors.push(new Error(`status: ${s.message}`)));
  client.on('advertise', (list) => { for (const c of list) channels.set(c.id, c); });
  client.on('unadvertise', (ids) => { for (const id of ids) unadvertised.add(id); });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    received.push({ channel: subscriptions.get(subscriptionId), timestamp, message: JSON.parse(decoder.decode(data)) });
  });
  assert.equal(ws.protocol, '', 'not open yet');
  const info = await serverInfo;
  assert.equal(ws.protocol, FoxgloveClient.SUPPORTED_SUBPROTOCOL);
  assert.match(info.name, /^guk /);

  const run = await api(server.url, 'POST', '/api/runs', { scenario: shortFig3(6), mode: 'live', speed: 2 }, { token: TOKEN });
  const ours = await until(() => {
    const list = [...channels.values()].filter((c) => c.topic.startsWith(`/run/${run.id}/`));
    return list.length === KINDS.length && list;
  }, 'the run\'s channels to be advertised');
  assert.deepEqual(ours.map((c) => c.topic).sort(), KINDS.map((k) => `/run/${run.id}/${k}`).sort());
  for (const channel of ours) {
    assert.equal(channel.encoding, 'json');
    assert.equal(channel.schemaEncoding, 'jsonschema');
    const published = { 'foxglove.SceneUpdate': foxgloveSchemas.SceneUpdate, 'foxglove.FrameTransforms': foxgloveSchemas.FrameTransforms, 'guk.FormationMetrics': metricsSchema }[channel.schemaName];
    assert.deepEqual(JSON.parse(channel.schema), published, `${channel.topic}: the published schema of ${channel.schemaName}`);
    subscriptions.set(client.subscribe(channel.id), channel);
  }
  await until(() => ours.every((c) => unadvertised.has(c.id)), 'the channels to be unadvertised when the run ends', 30_000);
  const stored = await until(async () => {
    const r = await api(server.url, 'GET', `/api/runs/${run.id}`, null, { token: TOKEN });
    return r.status === 'completed' && r;
  }, 'the run to be stored as completed');
  client.close();
  assert.deepEqual(errors, []);

  const byTime = await samplesByTime(run.id);
  const frameTimes = [...byTime.keys()];
  for (const kind of KINDS) {
    const messages = received.filter((r) => r.channel.topic.endsWith(`/${kind}`));
    assert.ok(messages.length > 0, `messages on ${kind}`);
    if (kind === 'leader_path') {
      // q₀ʳ sampled as POST /api/scenarios/trajectory samples it over [0, t_end].
      assert.equal(messages.length, 1, 'the leader path once');
      const trajectory = await api(server.url, 'POST', '/api/scenarios/trajectory', { scenario: shortFig3(6), samples: 1001, formation: false }, { token: TOKEN });
      const line = messages[0].message.entities.find((e) => e.id === 'leader_path').lines[0];
      assert.deepEqual(line.points.map((p) => [p.x, p.y]), trajectory.leader.map(([x, y]) => [x, y]));
    }
    let previous = -1;
    for (const { channel, timestamp, message } of messages) {
      validate(channel.schemaName, message, `${channel.topic} at ${timestamp}`);
      if (kind === 'leader_path') continue;
      const t = Number(timestamp) / 1e9;
      const k = frameTimes.findIndex((ft) => timeNs(ft) === timestamp);
      assert.ok(k >= 0, `${kind}: ${t} s is a stored frame's time`);
      // Every frame from the first one sent to the last: none skipped, none twice.
      if (previous >= 0) assert.equal(k, previous + 1, `${kind}: the frame after ${frameTimes[previous]}`);
      previous = k;
      checkMessage(kind, message, byTime.get(frameTimes[k]), `${channel.topic} at ${t}`);
    }
    if (kind !== 'leader_path') assert.equal(previous, frameTimes.length - 1, `${kind}: up to the last frame`);
  }
  assert.equal(stored.frames, frameTimes.length);
});

test('a region set during a live run is drawn after its time, live and in the MCAP file', async () => {
  const ws = new WebSocket(wsUrl(), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const channels = new Map();
  const scenes = []; // {t, message}
  let sceneSubscription = null;
  client.on('advertise', (list) => { for (const c of list) channels.set(c.id, c); });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    if (subscriptionId === sceneSubscription) scenes.push({ t: Number(timestamp) / 1e9, message: JSON.parse(decoder.decode(data)) });
  });
  await new Promise((resolve) => client.on('serverInfo', resolve));
  const run = await api(server.url, 'POST', '/api/runs', { scenario: shortFig3(8), mode: 'live', speed: 2 }, { token: TOKEN });
  const scene = await until(() => [...channels.values()].find((c) => c.topic === `/run/${run.id}/scene`), 'the scene channel');
  sceneSubscription = client.subscribe(scene.id);
  await until(() => scenes.length >= 3, 'scenes before the set');
  const region = { outer: { x: [-11, 51], y: [-16, 16] }, inner: { x: [-10, 50], y: [-15, 15] } };
  await api(server.url, 'POST', `/api/runs/${run.id}/control`, { cmd: 'set', region }, { token: TOKEN });
  await until(async () => (await api(server.url, 'GET', `/api/runs/${run.id}`, null, { token: TOKEN })).status === 'completed', 'the run to end', 30_000);
  client.close();
  const tSet = (await api(server.url, 'GET', `/api/runs/${run.id}/events`, null, { token: TOKEN })).find((e) => e.cmd === 'set').t;

  const given = loadPreset('paper-fig3').region;
  const xs = (line) => [Math.min(...line.points.map((p) => p.x)), Math.max(...line.points.map((p) => p.x))];
  const outerX = (message) => xs(message.entities.find((e) => e.id === 'region').lines[0]);
  const check = (list, what) => {
    const before = list.filter((s) => s.t < tSet);
    const afterSet = list.filter((s) => s.t > tSet);
    assert.ok(before.length > 0 && afterSet.length > 0, `${what}: scenes on both sides of t = ${tSet}`);
    for (const s of before) assert.deepEqual(outerX(s.message), given.outer.x, `${what} at ${s.t}: the scenario's region`);
    for (const s of afterSet) assert.deepEqual(outerX(s.message), region.outer.x, `${what} at ${s.t}: the region set at ${tSet}`);
  };
  check(scenes, 'live');
  const bytes = new Uint8Array(await (await fetch(new URL(`/api/runs/${run.id}/export.mcap?token=${TOKEN}`, server.url))).arrayBuffer());
  const { reader } = await readMcap(bytes);
  const stored = [];
  for await (const m of reader.readMessages({ topics: [`/run/${run.id}/scene`] })) {
    stored.push({ t: Number(m.logTime) / 1e9, message: JSON.parse(decoder.decode(m.data)) });
  }
  check(stored, 'export.mcap');
});

// Reads an MCAP file with @mcap/core: the indexed reader (summary, chunk indexes) and, for every
// CRC, the stream reader.
async function readMcap(bytes) {
  const readable = { size: async () => BigInt(bytes.length), read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)) };
  const reader = await McapIndexedReader.Initialize({ readable });
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const streamed = [];
  for (let record; (record = stream.nextRecord()) !== undefined;) streamed.push(record);
  assert.ok(stream.done(), 'the stream reader reached the closing magic');
  return { reader, streamed };
}

async function checkMcap(bytes, byTime, runName) {
  const { reader, streamed } = await readMcap(bytes);
  const frameTimes = [...byTime.keys()];
  const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
  assert.deepEqual(topics, KINDS.map((k) => `/run/${runName}/${k}`).sort());
  // A message per frame on three topics, the leader path once.
  assert.equal(reader.statistics.messageCount, BigInt(3 * frameTimes.length + 1));
  assert.ok(reader.chunkIndexes.length > 1, `chunks to seek among (${reader.chunkIndexes.length})`);
  assert.equal(streamed.filter((r) => r.type === 'Message').length, 3 * frameTimes.length + 1);
  assert.ok(streamed.some((r) => r.type === 'DataEnd' && r.dataSectionCrc !== 0), 'a data section CRC');

  const seen = new Map(KINDS.map((k) => [k, 0]));
  for await (const m of reader.readMessages()) {
    const channel = reader.channelsById.get(m.channelId);
    const schema = reader.schemasById.get(channel.schemaId);
    assert.equal(channel.messageEncoding, 'json');
    assert.equal(schema.encoding, 'jsonschema');
    const kind = channel.topic.split('/').pop();
    const message = JSON.parse(decoder.decode(m.data));
    validate(schema.name, message, `${channel.topic} at ${m.logTime}`);
    assert.equal(m.publishTime, m.logTime);
    if (kind !== 'leader_path') {
      const t = frameTimes[seen.get(kind)];
      assert.equal(m.logTime, timeNs(t), `${kind}: log time = the frame's simulated time`);
      checkMessage(kind, message, byTime.get(t), `${channel.topic} at ${t}`);
    }
    seen.set(kind, seen.get(kind) + 1);
  }
  for (const kind of ['scene', 'transforms', 'metrics']) assert.equal(seen.get(kind), frameTimes.length, kind);
  assert.deepEqual(JSON.parse(decoder.decode(reader.schemasById.get(1).data)), foxgloveSchemas.SceneUpdate);

  // A seek: from a time in the middle, the index gives that frame first and nothing earlier.
  const middle = frameTimes[Math.floor(frameTimes.length / 2)];
  let first = null;
  let count = 0;
  for await (const m of reader.readMessages({ startTime: timeNs(middle), topics: [`/run/${runName}/transforms`] })) {
    first ??= m;
    count++;
  }
  assert.equal(first.logTime, timeNs(middle));
  assert.equal(count, frameTimes.length - Math.floor(frameTimes.length / 2));
}

test('GET /api/runs/ID/export.mcap is an indexed MCAP file whose every message equals the stored samples', async () => {
  const run = await api(server.url, 'POST', '/api/runs', { scenario: shortFig3(120) }, { token: TOKEN });
  await until(async () => (await api(server.url, 'GET', `/api/runs/${run.id}`, null, { token: TOKEN })).status === 'completed', 'the batch run');
  const response = await fetch(new URL(`/api/runs/${run.id}/export.mcap`, server.url), { headers: { Authorization: `Bearer ${TOKEN}` } });
  assert.equal(response.status, 200);
  assert.equal(response.headers.get('content-type'), 'application/octet-stream');
  assert.match(response.headers.get('content-disposition'), new RegExp(`run-${run.id}\\.mcap`));
  const bytes = new Uint8Array(await response.arrayBuffer());
  await checkMcap(bytes, await samplesByTime(run.id), String(run.id));

  const missing = await fetch(new URL('/api/runs/999999/export.mcap', server.url), { headers: { Authorization: `Bearer ${TOKEN}` } });
  assert.equal(missing.status, 404);
  assert.equal((await missing.json()).error.code, 'not_found');
});

test('guk run --mcap writes the run as an MCAP file whose every message equals its samples.csv', async () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'guk-mcap-test-'));
  const scenarioFile = path.join(dir, 'fig3.json');
  fs.writeFileSync(scenarioFile, JSON.stringify(shortFig3(60)));
  const mcap = path.join(dir, 'run.mcap');
  const result = spawnSync(binary, ['run', scenarioFile, '--out', path.join(dir, 'out'), '--mcap', mcap], { encoding: 'utf8' });
  assert.equal(result.status, 0, result.stderr);
  assert.ok(!fs.existsSync(`${mcap}.partial`));
  const lines = fs.readFileSync(path.join(dir, 'out', 'samples.csv'), 'utf8').trim().split('\n');
  const columns = lines[0].split(',');
  const byTime = new Map();
  for (const line of lines.slice(1)) {
    const row = Object.fromEntries(line.split(',').map((v, k) => [columns[k], Number(v)]));
    if (!byTime.has(row.t)) byTime.set(row.t, []);
    byTime.get(row.t)[row.robot] = row;
  }
  await checkMcap(new Uint8Array(fs.readFileSync(mcap)), byTime, loadPreset('paper-fig3').name);

  // One file is one run: a sweep with --mcap is bad input, and nothing is written.
  const sweepFile = path.join(dir, 'sweep.json');
  fs.writeFileSync(sweepFile, JSON.stringify({ kind: 'sweep', scenario: 'fig3.json', grid: { alpha: [2, 4] } }));
  const sweep = spawnSync(binary, ['run', sweepFile, '--out', path.join(dir, 'sweep'), '--mcap', path.join(dir, 'sweep.mcap')], { encoding: 'utf8' });
  assert.equal(sweep.status, 2, sweep.stderr);
  assert.match(sweep.stderr, /--mcap writes the file of one scenario's run; .*sweep\.json is a sweep/);
  assert.ok(!fs.existsSync(path.join(dir, 'sweep.mcap')) && !fs.existsSync(path.join(dir, 'sweep')));
  fs.rmSync(dir, { recursive: true, force: true });
});

test('what a Foxglove client gets wrong is answered with an error status, and the connection stays open', async () => {
  const ws = new WebSocket(wsUrl(), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const statuses = [];
  let info = null;
  ws.on('message', (data, binary) => {
    if (binary) return;
    const message = JSON.parse(data.toString());
    if (message.op === 'status') statuses.push(message);
    if (message.op === 'serverInfo') info = message;
  });
  await until(() => info, 'serverInfo');
  const sent = [
    'not json',
    '['.repeat(1000),
    JSON.stringify({ op: 'fly' }),
    JSON.stringify({ op: 'subscribe' }),
    JSON.stringify({ op: 'subscribe', subscriptions: [{ id: 1, channelId: 99999 }] }),
  ];
  for (const text of sent) ws.send(text);
  ws.send(Buffer.from([1, 0, 0, 0, 0]), { binary: true });
  await until(() => statuses.length === sent.length + 1, `${sent.length + 1} statuses`);
  assert.equal(statuses.filter((s) => s.level === 2).length, sent.length, 'errors');
  assert.equal(statuses.filter((s) => s.level === 1).length, 1, 'a warning for the unknown channel');
  assert.match(statuses[0].message, /not JSON/);
  assert.match(statuses[1].message, /deep|nest|depth/i);
  assert.match(statuses[2].message, /'fly' is not supported/);
  assert.match(statuses[4].message, /no channel 99999/);
  assert.equal(ws.readyState, WebSocket.OPEN);
  ws.close();
});

test('the scene of a run with a disc constraint draws its two circles, orange exactly while samples.csv says it acts', async () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'guk-mcap-constraints-'));
  const scenario = loadPreset('circle-arena');
  scenario.sim.t_end = 60;
  const scenarioFile = path.join(dir, 'arena.json');
  fs.writeFileSync(scenarioFile, JSON.stringify(scenario));
  const mcap = path.join(dir, 'run.mcap');
  const result = spawnSync(binary, ['run', scenarioFile, '--out', path.join(dir, 'out'), '--mcap', mcap], { encoding: 'utf8' });
  assert.equal(result.status, 0, result.stderr);
  // c_arena_active per frame time, from guk run's own CSV.
  const lines = fs.readFileSync(path.join(dir, 'out', 'samples.csv'), 'utf8').trim().split('\n');
  const columns = lines[0].split(',');
  const activeAt = new Map();
  for (const line of lines.slice(1)) {
    const cells = line.split(',');
    activeAt.set(timeNs(Number(cells[0])), cells[columns.indexOf('c_arena_active')] === '1');
  }
  const { reader } = await readMcap(new Uint8Array(fs.readFileSync(mcap)));
  let frames = 0;
  let active = 0;
  for await (const m of reader.readMessages({ topics: [`/run/${scenario.name}/scene`] })) {
    const message = JSON.parse(decoder.decode(m.data));
    validate('foxglove.SceneUpdate', message, `scene at ${m.logTime}`);
    const entity = message.entities.find((e) => e.id === 'constraints');
    assert.ok(entity, 'a constraints entity');
    assert.equal(entity.lines.length, 2, 'the outer and the inner circle');
    const radii = [16, 15.5]; // the curves in bound order: outer, then inner
    entity.lines.forEach((line, k) => {
      assert.equal(line.type, 2, 'a line list');
      assert.ok(line.points.length > 100 && line.points.length % 2 === 0, `${line.points.length} points`);
      for (const p of line.points) assert.ok(Math.abs(Math.hypot(p.x - 10, p.y) - radii[k]) < 5e-3, `(${p.x}, ${p.y}) off radius ${radii[k]}`);
    });
    const orange = entity.lines[0].color.r > 0.9;
    assert.equal(orange, activeAt.get(m.logTime), `colour at ${m.logTime} against c_arena_active`);
    frames += 1;
    if (orange) active += 1;
  }
  assert.equal(frames, activeAt.size);
  assert.ok(active > 0 && active < frames, `active in ${active} of ${frames} frames`);
  fs.rmSync(dir, { recursive: true, force: true });
});
