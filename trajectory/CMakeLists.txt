# Filled by the work that builds this module (see docs/architecture.md).
