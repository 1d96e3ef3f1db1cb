// Placeholder translation unit so that a module library always has a source while it is grown.
