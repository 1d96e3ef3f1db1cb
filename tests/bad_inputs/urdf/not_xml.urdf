robot: {links: 6}
