"""The live console: a web page (and Lab Streaming Layer outlets) served by a process of its own
from a running session's shared memory. See docs/console.md.

`hipexo.console.launch.start_console` / `ConsoleLauncher` start it for a supervised session;
`hipexo.console.app.make_app` is the web application; `hipexo.console.source` reads a live
session or a recorded log; `hipexo.console.lsl` publishes on LSL.
"""
