"""The one error type of the package: an answer of the server that is not a success."""

from __future__ import annotations

import json
from typing import Dict, List, Optional


class GukError(Exception):
    """An error answer of `guk serve`: ``{"error": {"code", "message", "path"}}`` and its status.

    Attributes:
        status: the HTTP status (401, 404, 409, …); 0 when no HTTP answer came (a WebSocket
            closed without one, an unexpected body).
        code: the server's error code, e.g. ``invalid_scenario``, ``not_found``, ``unauthorized``.
        message: the server's message, as it wrote it.
        path: a JSON pointer into the request body (``/scenario/gains/alpha``), or ``""``.
        errors: every problem the server found, ``[{"path", "message"}]``, when it lists them
            (an invalid scenario or study); ``[]`` otherwise.
    """

    def __init__(self, status: int, code: str, message: str, path: str = "",
                 errors: Optional[List[Dict[str, str]]] = None) -> None:
        super().__init__(status, code, message, path)
        self.status = status
        self.code = code
        self.message = message
        self.path = path
        self.errors: List[Dict[str, str]] = list(errors or [])

    def __str__(self) -> str:
        # The path once: a message that begins with it already says where.
        where = self.path and not self.message.startswith(self.path)
        return f"{self.status} {self.code}{f' at {self.path}' if where else ''}: {self.message}"

    @classmethod
    def from_body(cls, status: int, body: bytes) -> "GukError":
        """The error a body carries; a body that is not the server's error shape keeps its text."""
        try:
            error = json.loads(body)["error"]
            return cls(status, str(error["code"]), str(error["message"]), str(error.get("path", "")),
                       error.get("errors"))
        except (ValueError, KeyError, TypeError):
            text = body[:300].decode("utf-8", errors="replace")
            return cls(status, "http_error", text)

