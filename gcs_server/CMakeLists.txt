# Ground station libraries land here (fleet, storage, http); see docs/architecture.md.
