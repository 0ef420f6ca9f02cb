# Filled by the work that builds these tests.
