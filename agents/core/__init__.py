"""Building blocks shared by every agent: buffer + GAE, policies, critics, encoders, second-order math, logs."""
