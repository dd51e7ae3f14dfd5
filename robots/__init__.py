"""Robot descriptions shipped with morphgnn (installed as ``morphgnn._robots``)."""
