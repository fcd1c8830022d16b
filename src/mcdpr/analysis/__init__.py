"""The analyses users call, over batches of poses: `evaluate`, `workspace`, `trajectory` and
`tension_distribution`."""
