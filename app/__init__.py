"""The HTTP service: FastAPI routes over the planning core, with problem-details errors."""
