# Filled by the work that builds this module.
