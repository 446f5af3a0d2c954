"""The opt-in ``grail-server`` (:mod:`.daemon`) and what a command does to use it (:mod:`.client`)."""
