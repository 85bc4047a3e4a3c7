"""A live run's WebSocket (``/api/runs/ID/stream``) as an iterator and as ``async for``.

Both kinds read the same messages: dicts for the server's JSON messages (``hello``, ``frame``,
``status``, ``end``, ``error``) and, on a binary stream, ``frame`` dicts decoded with numpy
(:func:`guk.frames.decode_frame`). Iteration ends after the ``end`` message or when the server
closes. Commands are the objects of ``POST /api/runs/ID/control``.
"""

from __future__ import annotations

import asyncio
import base64
import concurrent.futures
import http.client
import json
import os
import threading
import urllib.parse
from typing import Any, AsyncIterator, Dict, Iterator, Mapping, Optional, Union

import websockets

from .errors import GukError
from .frames import decode_frame

Message = Dict[str, Any]


def _connect_options(headers: Mapping[str, str]) -> Dict[str, Any]:
    """websockets before 14 names the request headers extra_headers, from 14 additional_headers."""
    major = int(websockets.__version__.split(".")[0])
    return {"additional_headers" if major >= 14 else "extra_headers": dict(headers)}


def _refusal(url: str, headers: Mapping[str, str], error: Exception) -> GukError:
    """The GukError of a refused upgrade with the server's error body.

    websockets before 14 keeps only the status of a refused handshake, so the upgrade request
    is sent once more with http.client, which reads the answer's body.
    """
    response = getattr(error, "response", None)  # websockets >= 14: InvalidStatus.response
    status = getattr(error, "status_code", None) or getattr(response, "status_code", 0)
    body = getattr(response, "body", None)
    if not body:
        parts = urllib.parse.urlsplit(url)
        connection_type = (http.client.HTTPSConnection if parts.scheme == "wss"
                           else http.client.HTTPConnection)
        connection = connection_type(parts.netloc, timeout=30)
        try:
            connection.request("GET", f"{parts.path}?{parts.query}", headers={
                **headers, "Upgrade": "websocket", "Connection": "Upgrade",
                "Sec-WebSocket-Version": "13",
                "Sec-WebSocket-Key": base64.b64encode(os.urandom(16)).decode()})
            answer = connection.getresponse()
            if answer.status == status:
                body = answer.read()
        except OSError:
            pass
        finally:
            connection.close()
    if body:
        return GukError.from_body(status, body)
    return GukError(status, "websocket_refused", f"the server refused the WebSocket ({error})")


def _decode(raw: Union[str, bytes]) -> Message:
    return decode_frame(raw) if isinstance(raw, bytes) else json.loads(raw)


class AsyncLiveRun:
    """A live run's stream for asyncio (from Client.live_async).

    ``async with`` it, ``async for`` its messages, ``await send()`` commands.

    Example::

        async with server.live_async(run) as live:   # server = guk.Client(…)
            async for message in live:
                if message["type"] == "frame" and message["t"] > 5:
                    await live.send({"cmd": "stop"})
                    break
    """

    def __init__(self, url: str, headers: Mapping[str, str], open_timeout: float) -> None:
        self.url = url
        self._headers = dict(headers)
        self._open_timeout = open_timeout
        self._socket: Any = None
        self._ended = False

    async def open(self) -> "AsyncLiveRun":
        """Opens the WebSocket (``async with`` does this)."""
        try:
            self._socket = await websockets.connect(
                self.url, max_size=None, open_timeout=self._open_timeout,
                **_connect_options(self._headers))
        except websockets.exceptions.InvalidHandshake as error:
            raise _refusal(self.url, self._headers, error) from None
        return self

    async def close(self) -> None:
        """The closing handshake (frames still in flight are read and dropped)."""
        if self._socket is not None:
            await self._socket.close()

    async def __aenter__(self) -> "AsyncLiveRun":
        return await self.open()

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    def __aiter__(self) -> AsyncIterator[Message]:
        return self

    async def __anext__(self) -> Message:
        message = await self.receive()
        if message is None:
            raise StopAsyncIteration
        return message

    async def receive(self) -> Optional[Message]:
        """The next message, or None after ``end`` or once the server has closed."""
        if self._ended:
            return None
        try:
            raw = await self._socket.recv()
        except websockets.exceptions.ConnectionClosed:
            self._ended = True
            return None
        message = _decode(raw)
        if message.get("type") == "end":
            self._ended = True
        return message

    async def send(self, command: Mapping[str, Any]) -> None:
        """Sends a command, e.g. ``{"cmd": "set", "alpha": 3}`` or ``{"cmd": "stop"}``.

        Raises:
            GukError: code ``stream_closed`` once the server has closed the stream.
        """
        try:
            await self._socket.send(json.dumps(dict(command)))
        except websockets.exceptions.ConnectionClosed as closed:
            raise GukError(0, "stream_closed", f"the stream has closed ({closed}): the run has "
                           f"ended or the server went away; {command!r} was not sent") from None


class LiveRun:
    """A live run's stream as a plain iterator (from Client.live).

    ``with`` it, ``for`` its messages, ``send()`` commands.

    The WebSocket runs on an event loop of its own in a background thread, so this works in
    scripts and in notebooks (whose kernel already runs an event loop) alike.

    Example::

        with server.live(run) as live:   # server = guk.Client(…)
            for message in live:
                if message["type"] == "frame" and message["t"] > 5:
                    live.send({"cmd": "stop"})
                    break
    """

    def __init__(self, url: str, headers: Mapping[str, str], timeout: float) -> None:
        self.url = url
        self._timeout = timeout
        self._stream = AsyncLiveRun(url, headers, timeout)
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, name="guk-live", daemon=True)
        self._thread.start()
        self._closed = False

    def _call(self, coroutine: Any, timeout: Optional[float] = None) -> Any:
        future = asyncio.run_coroutine_threadsafe(coroutine, self._loop)
        try:
            return future.result(timeout)
        except concurrent.futures.TimeoutError:
            future.cancel()  # a receive left waiting would refuse the next one
            raise

    def open(self) -> "LiveRun":
        """Opens the WebSocket (``with`` does this)."""
        try:
            self._call(self._stream.open(), self._timeout)
        except BaseException:
            self._stop_loop()
            raise
        return self

    def close(self) -> None:
        """The closing handshake, then the background thread ends."""
        if not self._closed:
            try:
                self._call(self._stream.close(), self._timeout)
            finally:
                self._stop_loop()

    def _stop_loop(self) -> None:
        self._closed = True
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join()
        self._loop.close()

    def __enter__(self) -> "LiveRun":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> Iterator[Message]:
        while True:
            message = self.receive()
            if message is None:
                return
            yield message

    def receive(self, timeout: Optional[float] = None) -> Optional[Message]:
        """The next message, or None after ``end`` or once the server has closed.

        Raises:
            concurrent.futures.TimeoutError: nothing came within ``timeout`` seconds.
        """
        return self._call(self._stream.receive(), timeout)

    def send(self, command: Mapping[str, Any]) -> None:
        """Sends a command, e.g. ``{"cmd": "set", "alpha": 3}`` or ``{"cmd": "stop"}``.

        Raises:
            GukError: code ``stream_closed`` once the server has closed the stream.
        """
        self._call(self._stream.send(command), self._timeout)
