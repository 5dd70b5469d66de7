"""Real clubs: fitting-shop units, whole-club builds, profile and club files, presets, the entries that choose a club."""
