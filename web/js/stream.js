// WebSocket client of /api/runs/ID/stream (DESIGN §4, §5): hello, frame, status, end, error from
// the server; pause, resume, step, speed, set, stop from us. Frames are handed on as they come;
// the scene draws only the newest one per animation frame.

import { api } from './api.js';
import { decodeFrame } from './frame-decoder.js';

export class RunStream {
  // query: more of the stream's parameters (the binary frame format, see frame-decoder.js).
  constructor(runId, handlers, fps = 30, query = '') {
    this.runId = runId;
    this.handlers = handlers;
    this.ended = false;
    this.closedByUs = false;
    this.socket = api.stream(runId, fps, query);
    this.socket.binaryType = 'arraybuffer';
    this.socket.addEventListener('message', (event) => this.onMessage(event));
    this.socket.addEventListener('close', (event) => this.onClose(event));
    // A failed connection also closes it: onClose reports it once, with the close code.
    this.socket.addEventListener('error', () => {});
    this.pending = [];
    this.socket.addEventListener('open', () => {
      for (const m of this.pending) this.socket.send(m);
      this.pending = [];
    });
  }

  onMessage(event) {
    if (event.data instanceof ArrayBuffer) {
      try {
        this.handlers.onFrame?.(decodeFrame(event.data));
      } catch (error) {
        this.handlers.onError?.({ message: `stream sent a frame that does not decode: ${error.message}` });
      }
      return;
    }
    let message;
    try {
      message = JSON.parse(event.data);
    } catch {
      this.handlers.onError?.({ message: `stream sent something that is not JSON: ${String(event.data).slice(0, 120)}` });
      return;
    }
    switch (message.type) {
      case 'hello': this.handlers.onHello?.(message); break;
      case 'frame': this.handlers.onFrame?.(message); break;
      case 'status': this.handlers.onStatus?.(message); break;
      case 'end': this.ended = true; this.handlers.onEnd?.(message); break;
      case 'error': this.handlers.onError?.(message.error && typeof message.error === 'object' ? message.error : message); break;
      default: this.handlers.onError?.({ message: `stream sent an unknown message type '${message.type}'` });
    }
  }

  // unexpected: the run had not ended and we did not close it (server gone, connection cut);
  // the page then says so and follows the run again once the server answers.
  onClose(event) {
    this.handlers.onClose?.(event, !this.closedByUs && !this.ended);
  }

  send(command) {
    const text = JSON.stringify(command);
    if (this.socket.readyState === WebSocket.OPEN) this.socket.send(text);
    else if (this.socket.readyState === WebSocket.CONNECTING) this.pending.push(text);
    else return false;
    return true;
  }

  close() {
    this.closedByUs = true;
    this.socket.close(1000);
  }
}
