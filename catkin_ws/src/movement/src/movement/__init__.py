"""Movement controller, its tasks (navigate, fine movement, arm) and smart exploration."""
