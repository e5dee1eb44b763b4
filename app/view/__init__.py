"""Seeing a mission in a browser: `bwi run ... --view` (live) and `bwi view --replay FILE`.

- scene.py:  what does not change during a run (floor maps, doors, rooms, the tree and its ports)
- live.py:   a running mission's trace records, scans and questions, handed to the server without
             ever making the tick loop wait
- replay.py: a recorded run (trace JSONL or our MCAP) read back as the same records
- server.py: the aiohttp server: the pages, the websocket, the touchscreen's answers, TLS
- guard.py:  who may talk to it: the names it answers to (Host, Origin), the token and its cookie,
             the rate of a page's answers
- static/:   the pages themselves (plain JavaScript, no build step)

Imports of app: `app.run` (a running mission, its trace) and `app.trees` (the tree and its ports); the
fleet and cli build on it.
"""
