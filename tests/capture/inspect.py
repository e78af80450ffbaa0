"""Opens a RenderDoc capture with RenderDoc's own Python module and prints what it holds as
one JSON object: RenderDoc's version, the capture's frames (its "Beginning of Capture"
markers), the counts of recorded calls by name (the structured data) and, from a replay on
the local device, the tree of actions: debug label regions with the draws and other actions
inside them.

Usage: python3 inspect.py FILE.rdc   (Debian's /usr/bin/python3 with python3-renderdoc)
"""
import json
import sys
from collections import Counter

import renderdoc as rd


def main(path):
    cap = rd.OpenCaptureFile()
    result = cap.OpenFile(path, "", None)
    if result != rd.ResultCode.Succeeded:
        raise SystemExit(f"{path}: RenderDoc cannot open it: {result}")
    chunks = [chunk.name for chunk in cap.GetStructuredData().chunks]
    out = {
        "version": rd.GetVersionString(),
        "frames": chunks.count("Internal::Beginning of Capture"),
        "calls": Counter(chunks),
        "replay": None,
        "actions": [],
    }
    if cap.LocalReplaySupport() == rd.ReplaySupport.Supported:
        result, controller = cap.OpenCapture(rd.ReplayOptions(), None)
        out["replay"] = "Succeeded" if result == rd.ResultCode.Succeeded else str(result)
        if result == rd.ResultCode.Succeeded:
            structured = controller.GetStructuredFile()

            def node(action):
                flags = action.flags
                return {
                    "name": action.GetName(structured),
                    "region": bool(flags & rd.ActionFlags.PushMarker),
                    "draw": bool(flags & rd.ActionFlags.Drawcall),
                    "indexed": bool(flags & rd.ActionFlags.Indexed),
                    "count": action.numIndices,
                    "children": [node(child) for child in action.children],
                }

            out["actions"] = [node(a) for a in controller.GetRootActions()]
            controller.Shutdown()
    cap.Shutdown()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
