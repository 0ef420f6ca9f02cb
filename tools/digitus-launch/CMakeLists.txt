# Filled by the work that builds this tool.
