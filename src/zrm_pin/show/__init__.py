"""Pictures of the arm: the paper's figures (matplotlib), the meshcat viewer and its loopback server."""
