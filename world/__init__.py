"""The building (floors, maps, semantic layers), the knowledge base and the ASP planner."""
