"""The app's screens: title, loading, cave (map + panel + status), help, save."""
