"""The web app of `mcdpr view`: a Starlette app with three fixed routes.

- ``GET /``: the page (``static/index.html``), ``GET /app.js``: its script. Both are read from
  the package once, when the app is made; no route takes a path, so no request can read or write
  a file of the machine.
- ``WS /ws``: one `ViewerState` per connection. The page sends changes as JSON text
  ``{"seq": n, "op": ..., ...}``; the server answers each batch of changes with one binary frame
  (`Frame.encode`) whose header carries the ``seq`` of the last change in the batch, which changes
  were rejected and why, and the time the analysis took. ``{"op": "download"}`` is answered with a
  JSON text message holding the robot file.

Changes that arrive while a frame is being computed are applied together, and only the state after
the last of them is drawn: a burst of changes (a drag) costs one map per frame, not one per
change, and the page never receives a frame older than one it has.
"""

from __future__ import annotations

import asyncio
import json
import time
from importlib.resources import files

from starlette.applications import Starlette
from starlette.responses import HTMLResponse, Response
from starlette.routing import Route, WebSocketRoute
from starlette.websockets import WebSocket, WebSocketDisconnect

from mcdpr.viewer.state import ChangeError, ViewerState

MAX_MESSAGE_CHARS = 2_000_000


def _asset(name: str) -> str:
    return (files("mcdpr.viewer") / "static" / name).read_text(encoding="utf-8")


def process(state: ViewerState, messages: list[str], *, pose: bool = True) -> list[bytes | str]:
    """Apply a batch of messages to ``state``; the replies to send, in order (text or binary).

    ``pose=False``: the frame leaves the pose's analysis pending (`pose_message` sends it).
    """
    start = time.perf_counter()
    replies: list[bytes | str] = []
    rejected, accepted = [], []
    last_seq, changed = None, False
    for text in messages:
        try:
            change = json.loads(text)
        except (json.JSONDecodeError, RecursionError):
            rejected.append({"seq": last_seq, "field": "", "message": "a change must be JSON"})
            changed = True
            continue
        seq = change.get("seq") if isinstance(change, dict) else None
        last_seq = seq if isinstance(seq, int) else last_seq
        if isinstance(change, dict) and change.get("op") == "download":
            replies.append(
                json.dumps({"type": "download", "seq": seq, "name": state.download_name(), "text": state.robot_text()})
            )
            continue
        changed = True
        where = change.get("field", "") if isinstance(change, dict) else ""
        if isinstance(change, dict) and change.get("op") == "load":
            where = "file"
        try:
            state.apply(change)
            accepted.append(where if isinstance(where, str) else "")
        except ChangeError as error:
            rejected.append({"seq": seq, "field": error.field, "message": str(error)})
    if changed:
        applied = time.perf_counter()
        frame = state.frame(pose=pose)
        frame.header["stages"]["apply_ms"] = 1000 * (applied - start)
        frame.header.update(seq=last_seq, rejected=rejected, accepted=accepted, batch=len(messages))
        frame.header["server_seconds"] = time.perf_counter() - start
        replies.append(frame.encode())
    return replies


def pose_message(state: ViewerState, seq) -> str:
    """The selected pose's analysis for the frame ``seq`` (JSON text)."""
    return json.dumps({"type": "pose", "seq": seq, "pose": state.pose_analysis()}, allow_nan=False)


async def _session(websocket: WebSocket, make_state) -> None:
    await websocket.accept()
    state = make_state()
    queue: asyncio.Queue = asyncio.Queue()

    async def read():
        try:
            while True:
                text = await websocket.receive_text()
                await queue.put(text)
        except (WebSocketDisconnect, RuntimeError, KeyError):
            pass
        finally:
            queue.put_nowait(None)

    reader = asyncio.create_task(read())
    owed = None  # the seq of the last frame sent whose pose's analysis is still to be sent
    try:
        await websocket.send_bytes((await asyncio.to_thread(_first_frame, state)).encode())
        while True:
            batch = [await queue.get()]
            while not queue.empty():
                batch.append(queue.get_nowait())
            closing = None in batch
            batch = [m for m in batch if m is not None]
            if batch:
                replies = await asyncio.to_thread(process, state, batch, pose=False)
                for reply in replies:
                    if isinstance(reply, bytes):
                        await websocket.send_bytes(reply)
                    else:
                        await websocket.send_text(reply)
                if any(isinstance(r, bytes) for r in replies):
                    owed = _seq_of(batch) if state.pose is not None else None
            # The pose's analysis (wrench sets, LPs) follows the map, unless newer changes wait.
            if owed is not None and queue.empty():
                await websocket.send_text(await asyncio.to_thread(pose_message, state, owed))
                owed = None
            if closing:
                break
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        reader.cancel()


def _seq_of(batch: list[str]):
    """The seq of the last change of a batch that has one (the seq its frame carries)."""
    for text in reversed(batch):
        try:
            change = json.loads(text)
        except (json.JSONDecodeError, RecursionError):
            continue
        if isinstance(change, dict) and isinstance(change.get("seq"), int):
            return change["seq"]
    return None


def _first_frame(state: ViewerState):
    frame = state.frame()
    frame.header.update(seq=0, rejected=[], accepted=[], batch=0, server_seconds=frame.header["map_seconds"])
    frame.header["stages"]["apply_ms"] = 0.0
    return frame


def create_app(make_state) -> Starlette:
    """The app; ``make_state()`` gives each connection its own `ViewerState`."""
    page, script = _asset("index.html"), _asset("app.js")

    async def index(request):
        return HTMLResponse(page, headers={"Cache-Control": "no-store"})

    async def app_js(request):
        return Response(script, media_type="text/javascript", headers={"Cache-Control": "no-store"})

    async def ws(websocket: WebSocket):
        await _session(websocket, make_state)

    routes = [Route("/", index), Route("/app.js", app_js), WebSocketRoute("/ws", ws)]
    return Starlette(routes=routes)


def serve(make_state, *, host: str = "127.0.0.1", port: int = 8050, ready=None) -> None:
    """Serve the app until interrupted (Ctrl-C). ``ready(url)`` is called once the socket listens.

    ``port=0`` picks a free port.
    """
    import socket
    import threading

    import uvicorn

    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as error:
        sock.close()
        from mcdpr.errors import McdprError

        raise McdprError(f"--host {host} --port {port}: cannot listen there: {error.strerror or error}") from None
    sock.listen(16)
    bound = sock.getsockname()[1]
    shown = f"[{host}]" if family == socket.AF_INET6 else host
    url = f"http://{shown}:{bound}/"
    # No per-message compression: frames are mostly class codes and float32 margins, and zlib
    # on both ends costs more than sending them over loopback.
    config = uvicorn.Config(
        create_app(make_state), log_level="warning", ws_max_size=4 * MAX_MESSAGE_CHARS, ws_per_message_deflate=False
    )
    server = uvicorn.Server(config)
    if ready is not None:
        threading.Timer(0.0, ready, args=(url,)).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
