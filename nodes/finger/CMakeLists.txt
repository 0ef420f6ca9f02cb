# Filled by the work that builds this node.
