"""Print the channels, message counts and per-episode energy of an exo-gym MCAP log.

    python -m exo_envs.logs.summary FILE.mcap

A file whose writer died (or that was cut) is read by the non-seeking reader up to its last
complete record: the summary says how many messages it recovered and the log time where it
stopped. A file that is not MCAP is an error (exit 2).
"""

from __future__ import annotations

import json
import sys
from collections import Counter, defaultdict

from exo_envs.optional import require

NonSeekingReader = require("mcap.reader").NonSeekingReader  # the 'logs' extra

MAGIC = b"\x89MCAP0\r\n"
"""The first bytes of every MCAP file."""


def read_log(path: str) -> dict:
    """Messages of a log: {"messages": [(topic, log_time_ns, dict, or None for a binary
    (protobuf) message such as the scene)], "truncated": bool, "error": str}. Raises
    ``ValueError`` for a file that is not MCAP."""
    messages, truncated, error = [], False, ""
    with open(path, "rb") as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise ValueError(f"{path} is not an MCAP file (its first bytes are not the MCAP magic)")
        f.seek(0)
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
    n = len(log["messages"])
    lines = [f"{path}: {n} messages"]
    if log["truncated"]:
        stop = f"after log time {log['messages'][-1][1] / 1e9:.3f} s" if n else "before the first message"
        lines[0] += f" recovered from a truncated file; it stops {stop} ({log['error']})"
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
    """A missing or non-MCAP file is one line on stderr and exit status 2."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m exo_envs.logs.summary FILE.mcap", file=sys.stderr)
        return 2
    try:
        print(summarize(argv[0]))
    except (ValueError, OSError) as exc:
        print(f"python -m exo_envs.logs.summary: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
