//! wbc-spec: the task-spec language (TOML data model, spans, spec-level validation).
