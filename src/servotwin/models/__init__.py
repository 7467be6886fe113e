"""The models: the two-input mass-spring-damper and the full servo models."""
