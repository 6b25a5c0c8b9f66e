"""One router per resource: plan, feasibility, systems, health."""
