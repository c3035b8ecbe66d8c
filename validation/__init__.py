"""validation: exact solutions, built-in scenes, engine adapters, metrics, sweeps, hard cases, report and the CLI."""
