# No viewer (the default): the run imports nothing of viser's.
{}
