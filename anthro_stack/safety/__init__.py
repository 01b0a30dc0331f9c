"""Pure clamp/validate functions and the guard that every command passes through."""
