"""`mcdpr view`: the interactive workspace explorer (needs the extra ``mcdpr[view]``).

`mcdpr.viewer.state` holds a session's robot and view and computes what the page draws, with no
web code; `mcdpr.viewer.server` is the Starlette app that serves the page and one state per
connection.
"""
