"""Process plumbing every stage shares: temporary folders, owner files, child Pythons, timings, start-up."""
