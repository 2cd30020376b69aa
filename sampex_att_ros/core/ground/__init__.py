"""The SAMPEX Data Center ground correction (seed 000 sections 3-7, Appendix A and B)."""
