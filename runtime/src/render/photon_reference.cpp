// placeholder, filled in by the scenes issue
