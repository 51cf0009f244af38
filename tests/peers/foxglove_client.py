"""A Foxglove client, as the Foxglove app is one: connects to launchsim's
WebSocket server with the subprotocol `foxglove.sdk.v1`, subscribes to every
channel it advertises, and writes what it got as JSON: the negotiated
subprotocol, the server info, every channel (topic, encoding, schema name and
encoding), the messages per topic, the motion samples (tick, the bits of the
truck's vertical acceleration, the log time) and the event log's texts.

    foxglove_client.py URL SECONDS OUT_JSON
"""
import asyncio
import json
import struct
import sys

import websockets

url, seconds, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]


async def main():
    res = {"subprotocol": None, "server": None, "channels": {}, "counts": {}, "samples": [], "events": []}
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None) as ws:
        res["subprotocol"] = ws.subprotocol
        subs = {}
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        while (left := end - loop.time()) > 0:
            try:
                msg = await asyncio.wait_for(ws.recv(), timeout=left)
            except asyncio.TimeoutError:
                break
            if isinstance(msg, str):
                m = json.loads(msg)
                if m["op"] == "serverInfo":
                    res["server"] = {"name": m["name"], "capabilities": m.get("capabilities", [])}
                elif m["op"] == "advertise":
                    new = []
                    for c in m["channels"]:
                        res["channels"][c["topic"]] = {"encoding": c["encoding"], "schemaName": c["schemaName"],
                                                       "schemaEncoding": c.get("schemaEncoding"),
                                                       "schema": bool(c.get("schema"))}
                        sid = len(subs) + 1
                        subs[sid] = c["topic"]
                        new.append({"id": sid, "channelId": c["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
            elif msg[0] == 1:  # messageData: opcode, subscription id, log time, payload
                sid, log_time = struct.unpack_from("<IQ", msg, 1)
                payload = msg[13:]
                topic = subs.get(sid, "?")
                res["counts"][topic] = res["counts"].get(topic, 0) + 1
                if topic.endswith("/motion"):
                    j = json.loads(payload)
                    res.setdefault("motion_example", j)
                    az = j["truck"]["acceleration_m_per_s2"][2]
                    res["samples"].append([j["tick"], struct.unpack("<Q", struct.pack("<d", az))[0], log_time])
                elif topic.endswith("/events"):
                    # foxglove.Log, protobuf: the message text is field 3 (a
                    # length-delimited string); a tiny reader for this one field.
                    i, text = 0, None
                    while i < len(payload):
                        key = payload[i]
                        i += 1
                        field, wire = key >> 3, key & 7
                        if wire == 2:
                            n, shift = 0, 0
                            while True:
                                b = payload[i]
                                i += 1
                                n |= (b & 0x7F) << shift
                                shift += 7
                                if b < 0x80:
                                    break
                            if field == 3:
                                text = payload[i:i + n].decode()
                            i += n
                        elif wire == 0:
                            while payload[i] & 0x80:
                                i += 1
                            i += 1
                        elif wire == 5:
                            i += 4
                        elif wire == 1:
                            i += 8
                        else:
                            break
                    res["events"].append(text)
    with open(out, "w") as f:
        json.dump(res, f, indent=1)
    print(f"{sum(res['counts'].values())} messages on {len(res['counts'])} channels")


asyncio.run(main())
