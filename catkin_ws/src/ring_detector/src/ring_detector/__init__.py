"""Ring detection in depth images, colour and approach point."""
