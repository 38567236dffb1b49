rover
