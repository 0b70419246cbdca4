"""analysis: contact area from experiment frames, friction curves and their landmarks, reports."""
