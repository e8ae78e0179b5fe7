# The vehicle simulator arrives with its issue.
