"""MCAP episode logs: schemas, the writer used by :class:`exo_envs.wrappers.McapRecorder`,
and a reader helper (``python -m exo_envs.logs.summary FILE.mcap``)."""
