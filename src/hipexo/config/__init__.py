"""Configuration: physical constants, paper defaults and pydantic models."""
