// The official Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient over
// `ws`) against `cordon run --live`: connects offering one subprotocol, subscribes to
// /scene, /mission and /events, decodes their messages with the schemas the server
// advertised (protobufjs from the FileDescriptorSet; JSON for /mission) and checks what a
// viewer draws. Prints a short transcript; exits 0 when everything was seen, 1 otherwise.
//
//   node client.mjs ws://127.0.0.1:PORT SUBPROTOCOL UGVS UAVS
//
// SUBPROTOCOL: foxglove.websocket.v1 (FoxgloveClient's own) or foxglove.sdk.v1.

import wsProtocol from "@foxglove/ws-protocol";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, subprotocol, ugvArg, uavArg] = process.argv.slice(2);
if (!url || !subprotocol || !ugvArg || !uavArg) {
  console.error("usage: node client.mjs URL SUBPROTOCOL UGVS UAVS");
  process.exit(2);
}
const want = { ugvs: Number(ugvArg), uavs: Number(uavArg) };
const SCENES = 20;
const deadline = Date.now() + 120_000;
const problems = [];
let closing = false;

function fail(why) {
  console.log(`FAIL: ${why}`);
  process.exit(1);
}

const channels = new Map(); // subscription id -> {topic, decode}
const seen = {
  scene: 0,
  mission: 0,
  events: [],
  times: { "/scene": [], "/mission": [], "/events": [] },
  entities: new Map(), // id -> what it drew, first time seen
  phases: [],
};

/** What the viewer does with each server message. */
function listen(client) {
  client.on("serverInfo", (info) => {
    console.log(`server ${JSON.stringify(info.name)} capabilities ${JSON.stringify(info.capabilities)}`);
  });
  client.on("advertise", (list) => {
    for (const ch of list) {
      if (!["/scene", "/mission", "/events"].includes(ch.topic)) continue;
      const decode = decoder(ch);
      const id = client.subscribe(ch.id);
      channels.set(id, { topic: ch.topic, decode });
      console.log(
        `advertise ${ch.topic}: ${ch.schemaName} (${ch.encoding}, schema ${ch.schemaEncoding}, ${ch.schema.length} chars) -> subscription ${id}`,
      );
    }
  });

  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const ch = channels.get(subscriptionId);
    if (!ch) return problems.push(`message on unknown subscription ${subscriptionId}`);
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const msg = ch.decode(bytes);
    seen.times[ch.topic].push(timestamp);
    const t = (Number(timestamp) / 1e9).toFixed(3);
    if (ch.topic === "/scene") {
      seen.scene += 1;
      for (const e of msg.entities) {
        if (!seen.entities.has(e.id)) {
          seen.entities.set(e.id, e);
          console.log(`scene t=${t} s: entity ${e.id} (${drew(e)})`);
        }
      }
    } else if (ch.topic === "/mission") {
      seen.mission += 1;
      if (seen.phases.at(-1) !== msg.phase) {
        seen.phases.push(msg.phase);
        console.log(`mission t=${t} s: tick ${msg.tick} phase ${msg.phase} column ${msg.column}`);
      }
    } else {
      seen.events.push(msg.message);
      console.log(`event t=${t} s: ${msg.message}`);
    }
    if (done()) finish(0, client);
  });
}

/** A client on a new socket; resolves to it once open, or to null (cordon is not up yet). */
function attempt() {
  const ws = new WebSocket(url, [subprotocol]);
  const client = new FoxgloveClient({ ws });
  listen(client);
  return new Promise((resolve) => {
    client.on("open", () => resolve({ ws, client }));
    client.on("error", (e) => {
      const why = String(e?.message ?? e);
      if (ws.readyState === WebSocket.OPEN) return problems.push(why);
      if (!why.includes("ECONNREFUSED")) console.log(`refused: ${why}`);
      resolve(null);
    });
  });
}

let conn = null;
while (!(conn = await attempt())) {
  if (Date.now() > deadline) fail(`no live server at ${url}`);
  await new Promise((r) => setTimeout(r, 100));
}
const { ws, client } = conn;
console.log(`connected ${url} subprotocol ${ws.protocol}`);
if (ws.protocol !== subprotocol) fail(`negotiated ${JSON.stringify(ws.protocol)}, offered ${subprotocol}`);

function decoder(ch) {
  if (ch.encoding === "protobuf") {
    if (ch.schemaEncoding !== "protobuf") fail(`${ch.topic}: schema encoding ${ch.schemaEncoding}`);
    const set = descriptor.FileDescriptorSet.decode(Buffer.from(ch.schema, "base64"));
    const type = protobuf.Root.fromDescriptor(set).lookupType(ch.schemaName);
    return (bytes) => type.toObject(type.decode(bytes), { longs: Number, defaults: true });
  }
  if (ch.encoding === "json") return (bytes) => JSON.parse(new TextDecoder().decode(bytes));
  fail(`${ch.topic}: encoding ${ch.encoding}`);
}

function drew(e) {
  const parts = [];
  for (const k of ["cubes", "spheres", "lines", "texts", "arrows", "cylinders", "models", "triangles"]) {
    if (e[k]?.length) parts.push(`${e[k].length} ${k}`);
  }
  return parts.join(", ") || "nothing";
}

function done() {
  const e = seen.entities;
  return seen.scene >= SCENES && seen.mission >= 1 && seen.events.length >= 1 && ["ugvs", "uavs", "columns", "guard_points"].every((id) => e.has(id));
}

function finish(code, client) {
  const e = seen.entities;
  const check = (ok, why) => ok || problems.push(why);
  check(e.get("ugvs")?.cubes?.length === want.ugvs, `ugvs: ${e.get("ugvs")?.cubes?.length} cubes, want ${want.ugvs}`);
  check(e.get("uavs")?.spheres?.length === want.uavs, `uavs: ${e.get("uavs")?.spheres?.length} spheres, want ${want.uavs}`);
  const texts = e.get("columns")?.texts?.map((x) => x.text) ?? [];
  check(texts.length > 0 && texts.every((x, i) => x === `column ${i + 1}`), `columns: labels ${JSON.stringify(texts)}`);
  check((e.get("columns")?.lines?.[0]?.points?.length ?? 0) === 8 * texts.length, "columns: 4 edges per column");
  check((e.get("guard_points")?.spheres?.length ?? 0) > 0, "guard_points: no spheres");
  check(seen.scene >= SCENES, `${seen.scene} scene updates, want ${SCENES}`);
  check(seen.mission >= 1 && seen.events.length >= 1, `${seen.mission} mission messages, ${seen.events.length} events`);
  for (const [topic, ts] of Object.entries(seen.times)) {
    const increasing = ts.every((x, i) => i === 0 || ts[i - 1] < x || (topic === "/events" && ts[i - 1] <= x));
    check(increasing, `${topic}: log times not increasing`);
  }
  const [t0, t1] = [seen.times["/scene"][0], seen.times["/scene"].at(-1)];
  console.log(
    `${seen.scene} scene updates (log time ${(Number(t0) / 1e9).toFixed(3)} .. ${(Number(t1) / 1e9).toFixed(3)} s), ` +
      `${seen.mission} mission messages, ${seen.events.length} events`,
  );
  console.log(
    `drawn: ${e.get("ugvs")?.cubes?.length} UGVs, ${e.get("uavs")?.spheres?.length} UAVs, ${texts.length} columns, ` +
      `${e.get("guard_points")?.spheres?.length} guard points; entities ${[...e.keys()].join(" ")}`,
  );
  for (const p of problems) console.log(`FAIL: ${p}`);
  const ok = code === 0 && problems.length === 0;
  console.log(ok ? "ok" : "FAIL");
  closing = true;
  client?.close();
  process.exit(ok ? 0 : 1);
}

client.on("close", () => {
  if (closing) return;
  problems.push("the server closed the connection before everything was seen");
  finish(1, client);
});
setTimeout(() => {
  problems.push("timed out");
  finish(1);
}, deadline - Date.now()).unref();
