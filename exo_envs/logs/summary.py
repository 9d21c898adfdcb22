"""Print the channels, message counts and per-episode energy of an exo-gym MCAP log.

    python -m exo_envs.logs.summary FILE.mcap

A file whose writer died is read up to its last complete chunk and reported as truncated.
"""

from __future__ import annotations

import json
import sys
from collections import Counter, defaultdict

from mcap.reader import NonSeekingReader


def read_log(path: str) -> dict:
    """Messages of a log: {"messages": [(topic, log_time_ns, dict, or None for a binary
    (protobuf) message such as the scene)], "truncated": bool}."""
    messages, truncated, error = [], False, ""
    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True)
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                data = json.loads(message.data) if channel.message_encoding == "json" else None
                messages.append((channel.topic, message.log_time, data))
        except Exception as exc:  # a writer killed mid-file: keep what was flushed
            truncated, error = True, f"{type(exc).__name__}: {exc}"
    return {"messages": messages, "truncated": truncated, "error": error}


def summarize(path: str) -> str:
    log = read_log(path)
    counts = Counter(topic for topic, _, _ in log["messages"])
    energy = defaultdict(list)
    for topic, _, data in log["messages"]:
        if topic == "/exo/energy":
            energy[data["episode"]].append(data)
    lines = [f"{path}: {len(log['messages'])} messages" + (f" (truncated: {log['error']})" if log["truncated"] else "")]
    lines += [f"  {topic:20s} {n:7d}" for topic, n in sorted(counts.items())]
    for ep, steps in sorted(energy.items()):
        W = [s["W"] for s in steps]
        adm = sum(s["admissible"] for s in steps)
        lines.append(
            f"  episode {ep}: {len(steps)} steps, total W {sum(W):.1f} J, mean W {sum(W) / len(W):.1f} J/step, "
            f"admissible {adm}/{len(steps)}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m exo_envs.logs.summary FILE.mcap", file=sys.stderr)
        return 2
    try:
        print(summarize(argv[0]))
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
