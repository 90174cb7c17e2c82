"""sdlrun: experiment runner for compliant, vision-guided manipulation."""

__version__ = "0.1.0"
