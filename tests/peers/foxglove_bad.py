"""Foxglove clients that misbehave, against launchsim's WebSocket server
(subprotocol foxglove.sdk.v1):

    foxglove_bad.py stall URL SECONDS   subscribe to every channel, then
                                        never read again (the server's
                                        queue and the socket fill up)
    foxglove_bad.py flood URL SECONDS   subscribe and unsubscribe every
                                        channel as fast as the socket takes it

Prints one line: what it did (`stall: subscribed N channels, held S s` /
`flood: K subscribe/unsubscribe pairs in S s`), or the error that ended it.
"""
import asyncio
import json
import sys

import websockets

mode, url, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])


async def channels(ws):
    """Reads until the first advertisement; its channel ids."""
    while True:
        m = await ws.recv()
        if isinstance(m, str):
            j = json.loads(m)
            if j["op"] == "advertise":
                return [c["id"] for c in j["channels"]]


async def main():
    # max_queue=1: the client library itself stops reading from the socket
    # once one message waits, so the kernel's buffers fill and TCP pushes
    # back on the server, as a hung app's would.
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None,
                                  max_queue=1, ping_interval=None) as ws:
        ids = await channels(ws)
        subs = [{"id": i + 1, "channelId": c} for i, c in enumerate(ids)]
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        if mode == "stall":
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            await asyncio.sleep(seconds)
            print(f"stall: subscribed {len(subs)} channels, held {seconds:.0f} s")
            return
        pairs = 0
        while loop.time() - t0 < seconds:
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [s["id"] for s in subs]}))
            pairs += 1
        print(f"flood: {pairs} subscribe/unsubscribe pairs in {loop.time() - t0:.0f} s")


try:
    asyncio.run(main())
except (websockets.ConnectionClosed, OSError) as e:
    print(f"{mode}: the server closed the connection: {e}")
