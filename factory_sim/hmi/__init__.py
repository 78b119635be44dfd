"""The browser control application (`factory-sim serve`): a steppable patrol session, the
camera view, the message format, and the WebSocket server that streams them.

Only `server` and `webpage` need the optional `websockets` package (the `hmi` extra); the rest
is plain simulation code that the core may use without it.
"""
