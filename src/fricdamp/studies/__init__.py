"""The source papers' experiments re-created end to end; each module has run(out_dir)."""
