"""The report's smallest HTML pieces, shared by its sections: escaping and the verdict badge."""

import html

#: the badge colour of each verdict of the claims table
BADGE_COLOUR = {"agree": "#2e7d32", "disagree": "#c62828", "inconclusive": "#a66a00", "not-run": "#707070"}


def esc(x):
    """``x`` as text safe inside HTML (quotes escaped too)."""
    return html.escape(str(x), quote=True)


def badge(verdict):
    """A coloured verdict label."""
    return f'<span class="badge" style="background:{BADGE_COLOUR[verdict]}">{esc(verdict)}</span>'
