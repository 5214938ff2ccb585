"""Analyses of models: hard cases, physics, fitting, the check and cost libraries."""
